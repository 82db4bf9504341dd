//! The XML side of the loader, run before urdf-rs: well-formedness (roxmltree, with the
//! position of a syntax error), the `<texture>` elements without a `filename` that urdf-rs
//! cannot read (removed, with a note), a check of every element urdf-rs deserializes (so that a
//! malformed one is named with its line instead of urdf-rs's position-less message) and, should
//! urdf-rs still fail, a search for the top-level element it fails on.
//!
//! The check mirrors urdf-rs 0.9's schema (`urdf_rs::deserialize`): the elements it reads are
//! `<robot>`'s `<link>`, `<joint>` and `<material>` children and their descendants below; the
//! rest (`<gazebo>`, `<transmission>`, namespaced extensions) it ignores, and so does the check.

use std::ops::Range;

use roxmltree::{Document, Node};

use crate::error::ModelError;

/// The parsed document and what the pre-pass learnt.
pub(super) struct Prepared<'a> {
    /// The original text, parsed (line numbers refer to it).
    pub doc: Document<'a>,
    /// The text urdf-rs reads: the original without the removed elements.
    pub cleaned: String,
    /// What was changed, as notes for [`Model::notes`](crate::Model::notes).
    pub notes: Vec<String>,
    /// Byte ranges of the original text that `cleaned` leaves out, sorted.
    removed: Vec<Range<usize>>,
}

/// Line (from 1) of a node's start.
pub(super) fn line_of(doc: &Document, node: Node) -> u32 {
    doc.text_pos_at(node.range().start).row
}

/// Parses `xml`, removes the `<texture>` elements without `filename` and checks the elements
/// urdf-rs reads.
pub(super) fn prepare<'a>(xml: &'a str, file: &str) -> Result<Prepared<'a>, ModelError> {
    let options = roxmltree::ParsingOptions { allow_dtd: true, ..Default::default() };
    let doc = Document::parse_with_options(xml, options).map_err(|e| {
        let pos = e.pos();
        let text = e.to_string();
        let message = text.strip_suffix(&format!(" at {pos}")).unwrap_or(&text).to_string();
        ModelError::Parse { file: file.to_string(), line: pos.row, column: pos.col, message }
    })?;
    let mut removed = Vec::new();
    let mut first_line = None;
    for node in doc.descendants().filter(|n| n.is_element() && n.tag_name().name() == "texture") {
        let in_material = node.parent_element().is_some_and(|p| p.tag_name().name() == "material");
        if in_material && node.attribute("filename").is_none() {
            first_line.get_or_insert_with(|| line_of(&doc, node));
            removed.push(node.range());
        }
    }
    let mut notes = Vec::new();
    if let Some(line) = first_line {
        let n = removed.len();
        let (s, were) = if n == 1 { ("", "was") } else { ("s", "were") };
        notes.push(format!(
            "{n} <texture> element{s} without a `filename` {were} ignored (the first on line {line}); \
             the model reads a material's colour only"
        ));
    }
    let cleaned = without(xml, 0..xml.len(), &removed);
    let prepared = Prepared { doc, cleaned, notes, removed };
    Checker { doc: &prepared.doc, file, version: version(prepared.doc.root_element()) }.robot()?;
    Ok(prepared)
}

/// `xml[range]` without the `removed` ranges inside it.
fn without(xml: &str, range: Range<usize>, removed: &[Range<usize>]) -> String {
    let mut out = String::with_capacity(range.len());
    let mut at = range.start;
    for r in removed.iter().filter(|r| r.start >= range.start && r.end <= range.end) {
        out.push_str(&xml[at..r.start]);
        at = r.end;
    }
    out.push_str(&xml[at..range.end]);
    out
}

/// The `version` of `<robot>` as (major, minor), 1.0 when absent or malformed (as urdf-rs).
fn version(robot: Node) -> (u32, u32) {
    robot
        .attribute("version")
        .and_then(|v| {
            let (major, minor) = v.trim().split_once('.')?;
            Some((major.parse().ok()?, minor.parse().ok()?))
        })
        .unwrap_or((1, 0))
}

/// urdf-rs failed on text the check accepted: find the top-level `<link>`, `<joint>` or
/// `<material>` it fails on by parsing each alone, and name it with its line. When none fails
/// alone, the error names `<robot>`.
pub(super) fn locate_urdf_rs_error(p: &Prepared, xml: &str, file: &str, message: &str) -> ModelError {
    let root = p.doc.root_element();
    let mut open = String::from("<robot name=\"probe\"");
    if let Some(v) = root.attribute("version") {
        open.push_str(&format!(" version=\"{}\"", escape(v)));
    }
    for ns in root.namespaces() {
        match ns.name() {
            Some("xml") => {}
            Some(prefix) => open.push_str(&format!(" xmlns:{prefix}=\"{}\"", escape(ns.uri()))),
            None => open.push_str(&format!(" xmlns=\"{}\"", escape(ns.uri()))),
        }
    }
    open.push('>');
    for node in root.children().filter(|n| n.is_element()) {
        if !matches!(node.tag_name().name(), "link" | "joint" | "material") {
            continue;
        }
        let alone = format!("{open}{}</robot>", without(xml, node.range(), &p.removed));
        if let Err(e) = urdf_rs::read_from_string(&alone) {
            return ModelError::Element {
                file: file.to_string(),
                line: line_of(&p.doc, node),
                element: describe(node),
                problem: format!("the URDF parser (urdf-rs) refuses it: {e}"),
            };
        }
    }
    ModelError::Element {
        file: file.to_string(),
        line: line_of(&p.doc, root),
        element: "<robot>".into(),
        problem: format!("the URDF parser (urdf-rs) refuses the document: {message}"),
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('"', "&quot;")
}

/// `<tag name="…">` (the name when the element has one), followed by the named link, joint or
/// material it belongs to.
fn describe(node: Node) -> String {
    let tag = node.tag_name().name();
    let mut out = match node.attribute("name") {
        Some(name) => format!("<{tag} name=\"{name}\">"),
        None => format!("<{tag}>"),
    };
    let owner = node.ancestors().skip(1).find(|a| {
        a.is_element()
            && matches!(a.tag_name().name(), "link" | "joint" | "material")
            && a.parent_element().is_some_and(|p| p.tag_name().name() == "robot")
    });
    if let Some(owner) = owner {
        let name = owner.attribute("name").unwrap_or("");
        out.push_str(&format!(" in {} `{name}`", owner.tag_name().name()));
    }
    out
}

/// The shapes a `<geometry>` may hold.
const SHAPES: &str =
    "box (size), cylinder (radius, length), sphere (radius), mesh (filename, scale) or capsule (radius, length)";

/// The allowed joint types (urdf-rs's; the model then refuses floating, planar and spherical with
/// its own message).
const JOINT_TYPES: [&str; 7] = ["revolute", "continuous", "prismatic", "fixed", "floating", "planar", "spherical"];

struct Checker<'a, 'i> {
    doc: &'a Document<'i>,
    file: &'a str,
    version: (u32, u32),
}

impl<'i> Checker<'_, 'i> {
    fn err(&self, node: Node, problem: String) -> ModelError {
        ModelError::Element {
            file: self.file.to_string(),
            line: line_of(self.doc, node),
            element: describe(node),
            problem,
        }
    }

    fn robot(&self) -> Result<(), ModelError> {
        let root = self.doc.root_element();
        if root.tag_name().name() != "robot" {
            return Err(
                self.err(root, "the document's root element must be <robot> (a URDF file describes one robot)".into())
            );
        }
        for node in root.children().filter(|n| n.is_element()) {
            match node.tag_name().name() {
                "link" => self.link(node)?,
                "joint" => self.joint(node)?,
                "material" => self.material(node)?,
                _ => {}
            }
        }
        Ok(())
    }

    /// Element children named `name`.
    fn children<'a>(&self, node: Node<'a, 'i>, name: &'a str) -> impl Iterator<Item = Node<'a, 'i>> + 'a {
        node.children().filter(move |c| c.is_element() && c.tag_name().name() == name)
    }

    /// The child `name`, at most one.
    fn optional<'a>(&self, node: Node<'a, 'i>, name: &'a str) -> Result<Option<Node<'a, 'i>>, ModelError> {
        let mut found = self.children(node, name);
        let first = found.next();
        if let Some(second) = found.next() {
            return Err(self.err(
                second,
                format!("is the second <{name}> of its parent (first on line {}); give at most one", {
                    line_of(self.doc, first.expect("a second implies a first"))
                }),
            ));
        }
        Ok(first)
    }

    /// The child `name`, exactly one.
    fn required<'a>(&self, node: Node<'a, 'i>, name: &'a str, what: &str) -> Result<Node<'a, 'i>, ModelError> {
        self.optional(node, name)?.ok_or_else(|| self.err(node, format!("has no <{name}>; give one ({what})")))
    }

    fn attr<'a>(&self, node: Node<'a, 'i>, name: &str, what: &str) -> Result<&'a str, ModelError> {
        node.attribute(name).ok_or_else(|| self.err(node, format!("has no `{name}` attribute; give {what}")))
    }

    /// A number attribute as urdf-rs reads it (`trim().parse::<f64>()`); `required` or not.
    fn number(&self, node: Node, name: &str, required: bool, what: &str) -> Result<(), ModelError> {
        match node.attribute(name) {
            None if required => Err(self.err(node, format!("has no `{name}` attribute; give {what}"))),
            None => Ok(()),
            Some(v) if v.trim().parse::<f64>().is_ok() => Ok(()),
            Some(v) => Err(self.err(node, format!("`{name}=\"{v}\"` is not a number; give {what}"))),
        }
    }

    /// An attribute of `n` whitespace-separated numbers.
    fn numbers(&self, node: Node, name: &str, n: usize, required: bool, what: &str) -> Result<(), ModelError> {
        let Some(v) = node.attribute(name) else {
            return if required {
                Err(self.err(node, format!("has no `{name}` attribute; give {what}")))
            } else {
                Ok(())
            };
        };
        let tokens: Vec<&str> = v.split_whitespace().collect();
        if tokens.len() != n || tokens.iter().any(|t| t.parse::<f64>().is_err()) {
            return Err(self.err(node, format!("`{name}=\"{v}\"` is not {n} numbers separated by spaces; give {what}")));
        }
        Ok(())
    }

    fn origin(&self, parent: Node) -> Result<(), ModelError> {
        let Some(o) = self.optional(parent, "origin")? else { return Ok(()) };
        self.numbers(o, "xyz", 3, false, "the position \"x y z\" in m")?;
        self.numbers(o, "rpy", 3, false, "the rotation \"roll pitch yaw\" in rad")?;
        if self.version >= (1, 1) && o.attribute("quat_xyzw").is_some() {
            if o.attribute("rpy").is_some() {
                return Err(self.err(o, "has both `rpy` and `quat_xyzw`; give one orientation".into()));
            }
            self.numbers(o, "quat_xyzw", 4, true, "a quaternion \"x y z w\"")?;
        }
        Ok(())
    }

    fn link(&self, link: Node) -> Result<(), ModelError> {
        self.attr(link, "name", "the link's name")?;
        if let Some(inertial) = self.optional(link, "inertial")? {
            self.origin(inertial)?;
            let mass = self.required(inertial, "mass", "<mass value=\"…\"/> in kg")?;
            self.number(mass, "value", true, "the mass in kg")?;
            let inertia = self.required(inertial, "inertia", "<inertia ixx=\"…\" ixy ixz iyy iyz izz/> in kg·m²")?;
            for k in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                self.number(inertia, k, true, "the six components ixx ixy ixz iyy iyz izz in kg·m²")?;
            }
        }
        for visual in self.children(link, "visual") {
            self.origin(visual)?;
            self.geometry(visual)?;
            if let Some(material) = self.optional(visual, "material")? {
                self.material(material)?;
            }
        }
        for collision in self.children(link, "collision") {
            self.origin(collision)?;
            self.geometry(collision)?;
        }
        Ok(())
    }

    fn geometry(&self, parent: Node) -> Result<(), ModelError> {
        let g = self.required(parent, "geometry", SHAPES)?;
        let mut shapes = g.children().filter(|c| c.is_element());
        let Some(shape) = shapes.next() else {
            return Err(self.err(g, format!("holds no shape; give one of {SHAPES}")));
        };
        if let Some(second) = shapes.next() {
            return Err(self.err(
                second,
                "is a second shape in one <geometry>; give one shape per <visual> or <collision>".into(),
            ));
        }
        let length = "a length in m";
        let radius = "a radius in m";
        match shape.tag_name().name() {
            "box" => self.numbers(shape, "size", 3, true, "the edge lengths \"x y z\" in m"),
            "cylinder" | "capsule" => {
                self.number(shape, "radius", true, radius)?;
                self.number(shape, "length", true, length)
            }
            "sphere" => self.number(shape, "radius", true, radius),
            "mesh" => {
                self.attr(shape, "filename", "the mesh file")?;
                self.numbers(shape, "scale", 3, false, "the scale per axis \"x y z\"")
            }
            other => Err(self.err(shape, format!("<{other}> is not a URDF shape; give one of {SHAPES}"))),
        }
    }

    fn material(&self, material: Node) -> Result<(), ModelError> {
        self.attr(material, "name", "the material's name (any, unique at <robot> level)")?;
        if let Some(color) = self.optional(material, "color")? {
            self.numbers(color, "rgba", 4, true, "the colour \"r g b a\", each in [0, 1]")?;
        }
        // Textures without `filename` are removed before urdf-rs reads the text (see `prepare`).
        let textures: Vec<Node> =
            self.children(material, "texture").filter(|t| t.attribute("filename").is_some()).collect();
        if let [first, second, ..] = textures.as_slice() {
            return Err(self.err(
                *second,
                format!("is the second <texture> of its material (first on line {}); give at most one", {
                    line_of(self.doc, *first)
                }),
            ));
        }
        Ok(())
    }

    fn joint(&self, joint: Node) -> Result<(), ModelError> {
        self.attr(joint, "name", "the joint's name")?;
        let kind = self.attr(joint, "type", &format!("one of {}", JOINT_TYPES.join(", ")))?;
        if !JOINT_TYPES.contains(&kind) {
            return Err(self
                .err(joint, format!("type=\"{kind}\" is not a URDF joint type; allowed: {}", JOINT_TYPES.join(", "))));
        }
        self.origin(joint)?;
        for role in ["parent", "child"] {
            let l = self.required(joint, role, &format!("<{role} link=\"…\"/>"))?;
            self.attr(l, "link", &format!("the {role} link's name"))?;
        }
        if let Some(axis) = self.optional(joint, "axis")? {
            self.numbers(axis, "xyz", 3, true, "the axis \"x y z\" in the joint frame")?;
        }
        if let Some(limit) = self.optional(joint, "limit")? {
            self.number(limit, "lower", false, "the lower limit in rad (m)")?;
            self.number(limit, "upper", false, "the upper limit in rad (m)")?;
            self.number(limit, "effort", false, "the effort limit in N·m (N)")?;
            self.number(limit, "velocity", true, "the speed limit in rad/s (m/s), as the URDF specification requires")?;
        }
        if let Some(c) = self.optional(joint, "calibration")? {
            self.number(c, "rising", false, "a position in rad (m)")?;
            self.number(c, "falling", false, "a position in rad (m)")?;
        }
        if let Some(d) = self.optional(joint, "dynamics")? {
            self.number(d, "damping", false, "a damping in N·m·s/rad")?;
            self.number(d, "friction", false, "a friction in N·m")?;
        }
        if let Some(m) = self.optional(joint, "mimic")? {
            self.attr(m, "joint", "the name of the joint it follows")?;
            self.number(m, "multiplier", false, "a number (default 1)")?;
            self.number(m, "offset", false, "an offset in rad (m) (default 0)")?;
        }
        if let Some(s) = self.optional(joint, "safety_controller")? {
            self.number(s, "soft_lower_limit", false, "a position in rad (m)")?;
            self.number(s, "soft_upper_limit", false, "a position in rad (m)")?;
            self.number(s, "k_position", false, "a gain")?;
            self.number(s, "k_velocity", true, "a gain, as the URDF specification requires")?;
        }
        Ok(())
    }
}

//! STL files (binary and ASCII) to welded triangles, through `stl_io`, with the checks that
//! turn a bad file into a message instead of garbage: the binary size against its triangle
//! count, non-finite coordinates, no triangles.

use std::io::Cursor;

/// Longest binary header accepted beyond the standard 80 bytes (see [`Stl::header_len`]).
const MAX_EXTRA_HEADER: usize = 64;

/// The triangles of an STL file, welded: vertices that are bit for bit equal are one.
#[derive(Debug)]
pub(crate) struct Stl {
    pub positions: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    /// Binary files: the header's length when it is not the standard 80 bytes. Such a file
    /// (the triangle count sits after a longer header, and the size fits that count exactly)
    /// is read anyway, but other STL readers reject it.
    pub header_len: Option<usize>,
}

fn count_at(bytes: &[u8], at: usize) -> Option<u64> {
    let b = bytes.get(at..at + 4)?;
    Some(u64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])))
}

/// Size of a binary STL with an `h`-byte header and `n` triangles.
fn binary_size(h: usize, n: u64) -> u64 {
    h as u64 + 4 + 50 * n
}

/// Reads an STL file's bytes. Binary when the triangle count after the 80-byte header fits
/// the size (even if the header starts with "solid", as some CAD exporters write it), ASCII
/// when the text starts with "solid", else a binary file with a longer header if exactly one
/// header length fits the size.
///
/// # Errors
/// What is wrong with the file, in words.
pub(crate) fn read(bytes: &[u8]) -> Result<Stl, String> {
    let len = bytes.len() as u64;
    let n80 = count_at(bytes, 80);
    let text = bytes.trim_ascii_start();
    let mut header_len = None;
    let mesh = if n80.is_some_and(|n| binary_size(80, n) <= len) {
        read_binary(bytes, 80)?
    } else if text.starts_with(b"solid") {
        // stl_io wants "solid " with a space; "solid" alone on its line is valid too.
        let rest = &text[5..];
        let mut fixed = Vec::with_capacity(text.len() + 1);
        fixed.extend_from_slice(b"solid ");
        fixed.extend_from_slice(rest.strip_prefix(b" ").unwrap_or(rest));
        stl_io::read_stl(&mut Cursor::new(fixed)).map_err(|e| format!("not a valid ASCII STL file: {e}"))?
    } else {
        let fits: Vec<usize> = (81..=80 + MAX_EXTRA_HEADER)
            .filter(|&h| count_at(bytes, h).is_some_and(|n| n > 0 && binary_size(h, n) == len))
            .collect();
        match (fits.as_slice(), n80) {
            ([h], _) => {
                header_len = Some(*h);
                read_binary(bytes, *h)?
            }
            (_, None) => {
                return Err(format!(
                    "not an STL file: {len} bytes is too short for a binary STL (84 at least), and it does not \
                     start with \"solid\" as an ASCII STL does"
                ))
            }
            (_, Some(n)) => {
                return Err(format!(
                    "not a valid binary STL file: its header counts {n} triangles, which take {} bytes, but the \
                     file has {len} (truncated, or not an STL file)",
                    binary_size(80, n)
                ))
            }
        }
    };
    let positions: Vec<[f32; 3]> = mesh.vertices.iter().map(|v| v.0).collect();
    if let Some(p) = positions.iter().find(|p| p.iter().any(|c| !c.is_finite())) {
        return Err(format!("a vertex is not finite: {p:?}"));
    }
    let n = positions.len();
    let mut triangles = Vec::with_capacity(mesh.faces.len());
    for f in &mesh.faces {
        let [a, b, c] = f.vertices;
        // stl_io's indices are its own, so always in range; checked anyway rather than trusted.
        if a.max(b).max(c) >= n {
            return Err("a triangle refers to a vertex that does not exist".to_string());
        }
        triangles.push([a as u32, b as u32, c as u32]);
    }
    if triangles.is_empty() {
        return Err("the file has no triangles".to_string());
    }
    Ok(Stl { positions, triangles, header_len })
}

/// Binary STL with an `h`-byte header: stl_io reads it with the header replaced by 80 zero
/// bytes (so that neither a "solid" header nor a longer one misleads it).
fn read_binary(bytes: &[u8], h: usize) -> Result<stl_io::IndexedMesh, String> {
    let mut fixed = Vec::with_capacity(80 + bytes.len() - h);
    fixed.extend_from_slice(&[0u8; 80]);
    fixed.extend_from_slice(&bytes[h..]);
    stl_io::read_stl(&mut Cursor::new(fixed)).map_err(|e| format!("not a valid binary STL file: {e}"))
}

/// A binary STL of `triangles` (each three corners), with an 80-byte header starting with
/// `header` and zero normals (as some exporters write them): for tests.
#[cfg(test)]
pub(crate) fn binary(header: &[u8], triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![b' '; 80];
    out[..header.len()].copy_from_slice(header);
    out.extend_from_slice(&(triangles.len() as u32).to_le_bytes());
    for t in triangles {
        out.extend_from_slice(&[0u8; 12]);
        for v in t {
            for c in v {
                out.extend_from_slice(&c.to_le_bytes());
            }
        }
        out.extend_from_slice(&[0u8; 2]);
    }
    out
}

/// The same triangles as ASCII STL, with wrong normals.
#[cfg(test)]
pub(crate) fn ascii(first_line: &str, triangles: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut s = format!("{first_line}\n");
    for t in triangles {
        s.push_str("  facet normal 0 0 -1\n    outer loop\n");
        for v in t {
            s.push_str(&format!("      vertex {:e} {:e} {:e}\n", v[0], v[1], v[2]));
        }
        s.push_str("    endloop\n  endfacet\n");
    }
    s.push_str("endsolid\n");
    s.into_bytes()
}

/// A tetrahedron with corners at the origin and on the three axes (1 m), wound
/// counter-clockwise seen from outside: for tests.
#[cfg(test)]
pub(crate) fn tetrahedron() -> Vec<[[f32; 3]; 3]> {
    let (o, x, y, z) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    vec![[o, y, x], [o, x, z], [o, z, y], [x, y, z]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_and_ascii_give_the_same_welded_mesh() {
        let t = tetrahedron();
        let variants = [
            binary(b"exported by a test", &t),
            // A CAD exporter's binary header that starts like an ASCII file.
            binary(b"solid part1", &t),
            ascii("solid tetrahedron", &t),
            ascii("solid", &t),
        ];
        for bytes in &variants {
            let stl = read(bytes).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(stl.positions.len(), 4, "welded: 4 corners");
            assert_eq!(stl.triangles.len(), 4);
            assert_eq!(stl.header_len, None);
            // Winding as in the file: the first triangle is (o, y, x).
            let p = |i: u32| stl.positions[i as usize];
            let [a, b, c] = stl.triangles[0];
            assert_eq!([p(a), p(b), p(c)], t[0]);
        }
    }

    #[test]
    fn a_longer_binary_header_is_read_and_reported() {
        // 83 bytes of header, then the count: what a writer that pads before formatting gives.
        let good = binary(b"", &tetrahedron());
        let mut long = vec![b' '; 83];
        long.extend_from_slice(&good[80..]);
        let stl = read(&long).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(stl.header_len, Some(83));
        assert_eq!(stl.triangles.len(), 4);
    }

    #[test]
    fn broken_files_are_named_errors() {
        let good = binary(b"", &tetrahedron());
        let cases: [(&[u8], &str); 5] = [
            (&good[..good.len() - 7], "counts 4 triangles"),
            (b"", "too short"),
            (b"PK\x03\x04 a zip file", "not an STL file"),
            (b"solid x\n  facet normal 0 0 1\n    outer loop\n      vertex 1 2\n", "ASCII STL"),
            (&binary(b"", &[]), "no triangles"),
        ];
        for (bytes, want) in cases {
            let err = read(bytes).expect_err(want);
            assert!(err.contains(want), "{err:?} should say {want:?}");
        }
        let nan = binary(b"", &[[[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]]);
        assert!(read(&nan).unwrap_err().contains("not finite"));
    }
}

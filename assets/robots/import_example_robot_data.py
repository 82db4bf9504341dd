#!/usr/bin/env python3
"""Re-creates assets/robots/g1 and assets/robots/talos from the PyPI package example-robot-data.

The project ships the result (so that a fresh clone runs and tests without a network); this
script says exactly where every shipped file comes from and makes the import repeatable:

    python3 -m venv /tmp/erd-venv && /tmp/erd-venv/bin/pip install numpy fast-simplification
    /tmp/erd-venv/bin/python assets/robots/import_example_robot_data.py [WHEEL]

WHEEL is example_robot_data-6.0.0-0-py3-none-any.whl; without it the script runs
`pip download example-robot-data==6.0.0 --no-deps`. The wheel's SHA-256 is checked.

What it writes, per robot:
- the URDF (and SRDF) byte for byte as upstream ships them (`package://` URIs are resolved by
  the project against the robot's folder, see docs/robots.md);
- every mesh a `<visual>` references, decimated to at most MAX_TRIANGLES triangles by quadric
  error simplification (fast-simplification), as binary STL at the same relative path. Collision
  meshes are not shipped: the project's dynamics use no collision geometry but the sole
  polygons, which the profiles give;
- the upstream README (licence and upstream address) and the package's LICENSE.
"""

import hashlib
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile

VERSION = "6.0.0"
WHEEL_SHA256 = "424092a8093411ac2cd4ccc0572382bfc6b5eb4833aa984ef5e671dd67cd0a6e"
PREFIX = "cmeel.prefix/share/example-robot-data/robots/"
MAX_TRIANGLES = 1000

# robot folder -> (upstream folder, files copied verbatim, URDF whose visual meshes are taken)
ROBOTS = {
    "g1": ("g1_description", ["urdf/g1_29dof_rev_1_0.urdf", "README.md"], "urdf/g1_29dof_rev_1_0.urdf"),
    "talos": (
        "talos_data",
        ["robots/talos_reduced.urdf", "srdf/talos.srdf", "README.md"],
        "robots/talos_reduced.urdf",
    ),
}


def read_stl(data):
    """Triangles of an STL file (binary or ASCII) as a list of 9-tuples."""
    if data[:5] == b"solid" and b"facet" in data[:1024]:
        tris, cur = [], []
        for line in data.decode("ascii", "replace").splitlines():
            words = line.split()
            if words and words[0] == "vertex":
                cur.extend(float(w) for w in words[1:4])
                if len(cur) == 9:
                    tris.append(tuple(cur))
                    cur = []
        return tris
    (n,) = struct.unpack_from("<I", data, 80)
    return [struct.unpack_from("<12f", data, 84 + 50 * k)[3:] for k in range(n)]


def write_stl(path, points, faces):
    import numpy as np

    with open(path, "wb") as out:
        out.write((b"decimated from example-robot-data %s" % VERSION.encode()).ljust(80, b" ")[:80])
        out.write(struct.pack("<I", len(faces)))
        for f in faces:
            a, b, c = (points[i] for i in f)
            n = np.cross(b - a, c - a)
            norm = np.linalg.norm(n)
            n = n / norm if norm > 0 else n
            out.write(struct.pack("<12fH", *n, *a, *b, *c, 0))


def decimate(data, dest):
    import fast_simplification
    import numpy as np

    tris = np.array(read_stl(data), dtype=np.float64).reshape(-1, 3, 3)
    # Weld identical corners so that the simplifier sees a connected surface.
    points, inverse = np.unique(tris.reshape(-1, 3), axis=0, return_inverse=True)
    faces = inverse.reshape(-1, 3)
    faces = faces[(faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])]
    if len(faces) > MAX_TRIANGLES:
        points, faces = fast_simplification.simplify(
            points.astype(np.float32), faces.astype(np.int32), target_reduction=1.0 - MAX_TRIANGLES / len(faces)
        )
    write_stl(dest, np.asarray(points, dtype=np.float64), faces)
    return len(tris), len(faces)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    with tempfile.TemporaryDirectory() as tmp:
        if len(sys.argv) > 1:
            wheel = sys.argv[1]
        else:
            subprocess.run(
                [sys.executable, "-m", "pip", "download", f"example-robot-data=={VERSION}", "--no-deps", "-d", tmp],
                check=True,
            )
            wheel = os.path.join(tmp, f"example_robot_data-{VERSION}-0-py3-none-any.whl")
        digest = hashlib.sha256(open(wheel, "rb").read()).hexdigest()
        if digest != WHEEL_SHA256:
            sys.exit(f"{wheel}: SHA-256 {digest}, expected {WHEEL_SHA256}")
        zf = zipfile.ZipFile(wheel)
        licence = zf.read(f"example_robot_data-{VERSION}.dist-info/licenses/LICENSE")
        for robot, (upstream, files, urdf) in ROBOTS.items():
            dest = os.path.join(here, robot)
            for sub in ("meshes", "urdf", "robots", "srdf"):
                shutil.rmtree(os.path.join(dest, sub), ignore_errors=True)
            os.makedirs(dest, exist_ok=True)
            for f in files:
                target = os.path.join(dest, "UPSTREAM_README.md" if f == "README.md" else os.path.basename(f))
                with open(target, "wb") as out:
                    out.write(zf.read(PREFIX + upstream + "/" + f))
            with open(os.path.join(dest, "LICENSE-example-robot-data"), "wb") as out:
                out.write(licence)
            root = ET.fromstring(zf.read(PREFIX + upstream + "/" + urdf))
            meshes = sorted({m.get("filename") for m in root.iter("visual") for m in m.iter("mesh")})
            total_in = total_out = 0
            for uri in meshes:
                rel = uri.split(upstream + "/", 1)[1]
                target = os.path.join(dest, rel)
                os.makedirs(os.path.dirname(target), exist_ok=True)
                n_in, n_out = decimate(zf.read(PREFIX + upstream + "/" + rel), target)
                total_in += n_in
                total_out += n_out
            print(f"{robot}: {len(meshes)} visual meshes, {total_in} -> {total_out} triangles")


if __name__ == "__main__":
    main()

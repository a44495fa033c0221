"""The README's mesh pictures: PLY reading and rasterisation."""
import struct

import numpy as np
import pytest

from knobfusion import mesh_render


def write_binary_ply(path, verts, faces):
    header = (
        "ply\nformat binary_little_endian 1.0\n"
        f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
        f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    body = b"".join(struct.pack("<3f", *v) for v in verts)
    body += b"".join(struct.pack("<B3i", 3, *f) for f in faces)
    path.write_bytes(header.encode() + body)


def cube():
    verts = [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return np.array(verts, float), np.array(faces)


def test_reads_binary_ply(tmp_path):
    verts, faces = cube()
    write_binary_ply(tmp_path / "c.ply", verts, faces)
    v, f = mesh_render.read_ply(tmp_path / "c.ply")
    assert np.allclose(v, verts)
    assert (f == faces).all()


def test_renders_a_cube_in_the_middle(tmp_path):
    verts, faces = cube()
    image = mesh_render.render(verts, faces, 200, 30, -20)
    assert image.shape == (150, 200)
    covered = image < 1.0
    assert covered[75, 100], "the cube's centre is covered"
    assert not covered[0, 0] and not covered[-1, -1], "corners stay background"
    assert 0.05 < covered.mean() < 0.6
    assert len(np.unique(image[covered])) >= 2, "faces of different orientation are shaded differently"


def test_rejects_non_ply(tmp_path):
    (tmp_path / "x.ply").write_text("not a mesh")
    with pytest.raises(ValueError, match="not a PLY"):
        mesh_render.read_ply(tmp_path / "x.ply")
    assert mesh_render.main([str(tmp_path / "x.ply"), str(tmp_path / "o.png")]) == 1

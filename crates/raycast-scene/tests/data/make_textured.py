#!/usr/bin/env python3
"""Writes the textured test files beside this script (standard library only).

Run from anywhere: `python3 crates/raycast-scene/tests/data/make_textured.py`. The files are
committed; this script documents how each was made.

`checker.png` is an 8 x 8 sRGB image of four 4 x 4 quadrants of distinct colours, so that a
flipped `u` or `v` shows: top-left red, top-right green, bottom-left blue, bottom-right
(255, 255, 128). Every mesh is the square [-1, 1]^2 in z = 0 facing +z, textured so the image
appears upright when seen from +z: OBJ puts uv (0, 0) at the bottom-left corner (-1, -1),
glTF at the top-left corner (-1, 1), each format's convention.
"""
import base64
import json
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))

QUADRANTS = {(0, 0): (255, 0, 0), (1, 0): (0, 255, 0), (0, 1): (0, 0, 255), (1, 1): (255, 255, 128)}


def png(width, height, pixel):
    """An 8-bit RGB PNG; `pixel(x, y)` with row 0 at the top."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


CHECKER = png(8, 8, lambda x, y: QUADRANTS[(x // 4, y // 4)])

# Corners counter-clockwise from the bottom left, seen from +z.
POS = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
UV_OBJ = [(0, 0), (1, 0), (1, 1), (0, 1)]
UV_GLTF = [(u, 1 - v) for u, v in UV_OBJ]
TRIS = [0, 1, 2, 0, 2, 3]


def write(name, data, mode="w"):
    with open(os.path.join(HERE, name), mode) as f:
        f.write(data)


def obj(name, mtl):
    lines = ["# made by make_textured.py", f"mtllib {name}.mtl"]
    lines += [f"v {x} {y} {z}" for x, y, z in POS]
    lines += [f"vt {u} {v}" for u, v in UV_OBJ]
    lines += ["vn 0 0 1", f"usemtl {name}", "f 1/1/1 2/2/1 3/3/1 4/4/1", ""]
    write(f"{name}.obj", "\n".join(lines))
    write(f"{name}.mtl", f"# made by make_textured.py\nnewmtl {name}\n{mtl}\n")


def gltf_buffer(image=None):
    """Positions, normals, uvs, u16 indices and (optionally) an image, each 4-aligned."""
    parts = [
        b"".join(struct.pack("<3f", *p) for p in POS),
        struct.pack("<3f", 0, 0, 1) * 4,
        b"".join(struct.pack("<2f", *t) for t in UV_GLTF),
        struct.pack("<6H", *TRIS),
    ]
    if image is not None:
        parts.append(image)
    data, views = b"", []
    for p in parts:
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(p)})
        data += p + b"\0" * (-len(p) % 4)
    return data, views


def gltf_doc(data, views, uri, material, images=None):
    doc = {
        "asset": {"version": "2.0", "generator": "raycast make_textured.py"},
        "buffers": [{"byteLength": len(data), **({"uri": uri} if uri else {})}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-1, -1, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "materials": [material],
        "meshes": [{"name": "quad", "primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "quad", "mesh": 0}],
    }
    if images is not None:
        doc["images"] = images
        doc["textures"] = [{"source": 0}]
    return doc


def data_uri(data, mime="application/octet-stream"):
    return f"data:{mime};base64," + base64.b64encode(data).decode()


def glb(doc, bin_chunk):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_chunk += b"\0" * (-len(bin_chunk) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_chunk), 0x004E4942) + bin_chunk
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body


TEXTURED = {"name": "checker", "pbrMetallicRoughness": {
    "baseColorFactor": [1, 1, 0.5, 1], "baseColorTexture": {"index": 0}, "metallicFactor": 0}}

write("checker.png", CHECKER, "wb")

# OBJ: Kd multiplies map_Kd (MTL appendix B2); the map statement carries an option.
obj("checker_quad", "Kd 1 1 0.5\nmap_Kd -bm 1 checker.png")
obj("missing_map", "Kd 1 1 1\nmap_Kd no_such.png")
obj("glowing", "Kd 0.5 0.5 0.5\nKe 4 2 1")
write("not_an_image.png", "this is text, not a PNG\n")
obj("bad_map", "Kd 1 1 1\nmap_Kd not_an_image.png")

# glTF, external image file, buffer as a data URI.
data, views = gltf_buffer()
write("checker_quad.gltf", json.dumps(gltf_doc(data, views, data_uri(data), TEXTURED,
                                               [{"uri": "checker.png"}]), indent=1))
# GLB, the image in a buffer view of the BIN chunk.
data, views = gltf_buffer(CHECKER)
write("checker_quad.glb", glb(gltf_doc(data, views, None, TEXTURED,
                                       [{"bufferView": 4, "mimeType": "image/png"}]), data), "wb")
# glTF, the image as a data URI.
data, views = gltf_buffer()
write("checker_datauri.gltf", json.dumps(gltf_doc(data, views, data_uri(data), TEXTURED,
                                                  [{"uri": data_uri(CHECKER, "image/png")}]), indent=1))
# glTF naming an image that does not exist, and an emitter without a texture.
write("missing_image.gltf", json.dumps(gltf_doc(data, views, data_uri(data), TEXTURED,
                                                [{"uri": "no_such.png"}]), indent=1))
write("glowing.gltf", json.dumps(gltf_doc(data, views, data_uri(data), {
    "name": "lamp", "emissiveFactor": [1, 0.5, 0.25]}), indent=1))

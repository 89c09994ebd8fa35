#!/usr/bin/env python3
"""Writes the small glTF test files beside this script (standard library only).

Run from anywhere: `python3 crates/raycast-mesh/tests/data/make_gltf.py`. The files are
committed; this script documents how each was made and what is wrong with the bad ones.
"""
import base64
import copy
import json
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))

# A unit square in z = 0, normals +z, uvs as normalised u16.
POS = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
NRM = [(0, 0, 1)] * 4
UV = [(0, 0), (65535, 0), (65535, 65535), (0, 65535)]
TRIS = [0, 1, 2, 0, 2, 3]

F32, U8, U16, U32 = 5126, 5121, 5123, 5125


def pad4(b):
    return b + b"\0" * (-len(b) % 4)


def quad_buffer(index_type, positions=POS):
    """Bytes and views: positions, normals, uvs, indices (each 4-aligned)."""
    fmt = {U8: "B", U16: "H", U32: "I"}[index_type]
    parts = [
        b"".join(struct.pack("<3f", *p) for p in positions),
        b"".join(struct.pack("<3f", *n) for n in NRM),
        b"".join(struct.pack("<2H", *t) for t in UV),
        struct.pack("<%d%s" % (len(TRIS), fmt), *TRIS),
    ]
    data, views = b"", []
    for p in parts:
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(p)})
        data += pad4(p)
    return data, views


def quad_doc(index_type, uri, data, views):
    return {
        "asset": {"version": "2.0", "generator": "raycast make_gltf.py"},
        "buffers": [{"byteLength": len(data), **({"uri": uri} if uri else {})}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": F32, "count": 4, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": F32, "count": 4, "type": "VEC3"},
            {"bufferView": 2, "componentType": U16, "normalized": True, "count": 4, "type": "VEC2"},
            {"bufferView": 3, "componentType": index_type, "count": 6, "type": "SCALAR"},
        ],
        "materials": [{
            "name": "red",
            "pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1], "metallicFactor": 0.5,
                                     "roughnessFactor": 0.25},
            "emissiveFactor": [0, 0, 0.5],
        }],
        "meshes": [{"name": "quad", "primitives": [
            {"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "scene": 0,
        "scenes": [{"nodes": [0, 2]}],
        "nodes": [
            {"name": "parent", "translation": [0, 0, 5], "children": [1]},
            {"name": "child", "scale": [2, 2, 2], "mesh": 0},
            {"name": "eye", "translation": [0, 0, 10], "camera": 0},
        ],
        "cameras": [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}],
    }


def data_uri(data):
    return "data:application/octet-stream;base64," + base64.b64encode(data).decode()


def write_json(name, doc):
    with open(os.path.join(HERE, name), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


def write_glb(name, doc, bin_data):
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    bin_data = pad4(bin_data)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_data), 0x004E4942) + bin_data
    with open(os.path.join(HERE, name), "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


def main():
    # 1. External .bin, u16 indices, hierarchy parent(translate) -> child(scale), perspective camera.
    data, views = quad_buffer(U16)
    with open(os.path.join(HERE, "quad.bin"), "wb") as f:
        f.write(data)
    write_json("quad.gltf", quad_doc(U16, "quad.bin", data, views))

    # 2. Data URI, u8 indices; two primitives (indexed triangles, non-indexed fan); the mesh
    #    placed by two nodes, one with a matrix (rotate 90 deg about z), one with a quaternion.
    data, views = quad_buffer(U8)
    doc = quad_doc(U8, data_uri(data), data, views)
    doc["meshes"][0]["primitives"].append({"attributes": {"POSITION": 0}, "mode": 6})
    doc["nodes"] = [
        {"name": "m", "mesh": 0, "matrix": [0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 3, 0, 0, 1]},
        {"name": "q", "mesh": 0, "rotation": [0, 0, 0.7071067811865476, 0.7071067811865476]},
    ]
    doc["scenes"] = [{"nodes": [0, 1]}]
    del doc["cameras"]
    write_json("quad_datauri.gltf", doc)

    # 3. GLB, u32 indices, sparse positions (vertex 2 moved to (1, 1, 1)), orthographic camera.
    data, views = quad_buffer(U32)
    sparse_at = len(data)
    data += struct.pack("<I", 2) + struct.pack("<3f", 1, 1, 1)
    views += [{"buffer": 0, "byteOffset": sparse_at, "byteLength": 4},
              {"buffer": 0, "byteOffset": sparse_at + 4, "byteLength": 12}]
    doc = quad_doc(U32, None, data, views)
    doc["accessors"][0]["sparse"] = {"count": 1,
                                     "indices": {"bufferView": 4, "componentType": U32},
                                     "values": {"bufferView": 5}}
    doc["accessors"][0]["max"] = [1, 1, 1]
    doc["cameras"] = [{"type": "orthographic",
                       "orthographic": {"xmag": 4, "ymag": 3, "znear": 0.1, "zfar": 100}}]
    write_glb("quad.glb", doc, data)

    # 4. KHR_lights_punctual: a point light (colour, intensity, range), a spot light turned
    #    to look down -y (rotation -90 deg about x) with its cone angles, and a default
    #    directional light and a second use of the point light (both children of the translated
    #    parent, in that order); a camera with an aspect ratio and zfar.
    data, views = quad_buffer(U16)
    doc = quad_doc(U16, data_uri(data), data, views)
    doc["extensionsUsed"] = ["KHR_lights_punctual"]
    doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"name": "bulb", "type": "point", "color": [1, 0.5, 0.25], "intensity": 20, "range": 9},
        {"type": "spot", "intensity": 5,
         "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.5}},
        {"type": "directional"},
    ]}}
    doc["nodes"] += [
        {"name": "bulb", "translation": [1, 2, 3],
         "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "spot", "translation": [0, 4, 0], "rotation": [-0.7071067811865476, 0, 0, 0.7071067811865476],
         "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"name": "sun", "extensions": {"KHR_lights_punctual": {"light": 2}}},
        {"name": "bulb2", "translation": [0, 1, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
    ]
    doc["nodes"][0]["children"] = [1, 5, 6]
    doc["scenes"] = [{"nodes": [0, 2, 3, 4]}]
    doc["cameras"][0]["perspective"].update(aspectRatio=2.0, zfar=50)
    write_json("lights.gltf", doc)

    # Malformed files, each wrong in one way.
    data, views = quad_buffer(U16)
    good = quad_doc(U16, data_uri(data), data, views)

    def bad(name, change, buffer=data):
        doc = copy.deepcopy(good)
        doc["buffers"][0]["uri"] = data_uri(buffer)
        change(doc)
        write_json(name, doc)

    # An index (7) past the 4 vertices.
    tris = bytearray(data)
    struct.pack_into("<H", tris, views[3]["byteOffset"] + 4, 7)
    bad("bad_index.gltf", lambda d: None, bytes(tris))
    # A NaN vertex coordinate.
    nan = bytearray(data)
    struct.pack_into("<f", nan, 4 * 3 + 1 * 4, float("nan"))
    bad("nan_vertex.gltf", lambda d: None, bytes(nan))
    # The buffer declares more bytes than its data URI holds.
    bad("short_buffer.gltf", lambda d: d["buffers"][0].update(byteLength=len(data) + 100))
    # The position accessor claims 40 elements in a view of 4.
    bad("view_overflow.gltf", lambda d: d["accessors"][0].update(count=40))
    # The external buffer does not exist.
    bad("missing_bin.gltf", lambda d: d["buffers"][0].update(uri="not_here.bin"))
    # The node graph has a cycle.
    bad("cycle.gltf", lambda d: d["nodes"][1].update(children=[0]))
    # A required extension nobody here implements.
    bad("required_ext.gltf", lambda d: d.update(extensionsRequired=["KHR_draco_mesh_compression"],
                                                extensionsUsed=["KHR_draco_mesh_compression"]))
    # Float indices.
    bad("float_indices.gltf", lambda d: d["accessors"][3].update(componentType=F32, count=1))
    # Only a points primitive: nothing to trace.
    bad("points.gltf", lambda d: d["meshes"][0]["primitives"][0].update(mode=0))
    # Broken JSON.
    text = json.dumps(good)
    with open(os.path.join(HERE, "bad_json.gltf"), "w") as f:
        f.write(text[: len(text) // 2])


if __name__ == "__main__":
    main()

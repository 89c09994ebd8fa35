#!/usr/bin/env python3
"""Writes the model-as-scene test files beside this script (standard library only).

Run from anywhere: `python3 crates/raycast-scene/tests/data/make_model.py`. The files are
committed; this script documents how each was made.

`lit_model.gltf` (buffer as a data URI): a grey floor, the square [-2, 2]^2 in y = 0, and a
red square [-0.3, 0.3]^2 at y = 0.5 above its middle, both facing +y. A camera at (0, 5, 0)
looks straight down (its node turned -90 deg about x: local -z is world -y and local +y is
world -z), yfov 60 deg, aspect ratio 1.5, so image right is +x and the red square sits at
the image centre. KHR_lights_punctual: a spot light at (1.2, 3, 0) shining down (the same
turn), cone 0.15 / 0.25 rad, 30 cd, and a weak point light (2 cd) at (0, 2, 0).

`framed.glb`: the same two squares moved by (10, 3, -4) with no camera and no light, for
the framing camera and the default light rig.
"""
import base64
import json
import math
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))


def square(s, y):
    """Corners counter-clockwise seen from +y."""
    return [(-s, y, -s), (-s, y, s), (s, y, s), (s, y, -s)]


def buffer():
    parts = [
        b"".join(struct.pack("<3f", *p) for p in square(2, 0)),
        b"".join(struct.pack("<3f", *p) for p in square(0.3, 0.5)),
        struct.pack("<3f", 0, 1, 0) * 4,
        struct.pack("<6H", 0, 1, 2, 0, 2, 3),
    ]
    data, views = b"", []
    for p in parts:
        views.append({"buffer": 0, "byteOffset": len(data), "byteLength": len(p)})
        data += p + b"\0" * (-len(p) % 4)
    return data, views


def doc(data, views, uri):
    return {
        "asset": {"version": "2.0", "generator": "raycast make_model.py"},
        "buffers": [{"byteLength": len(data), **({"uri": uri} if uri else {})}],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-2, 0, -2], "max": [2, 0, 2]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-0.3, 0.5, -0.3], "max": [0.3, 0.5, 0.3]},
            {"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC3"},
            {"bufferView": 3, "componentType": 5123, "count": 6, "type": "SCALAR"},
        ],
        "materials": [
            {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1],
                                                       "metallicFactor": 0}},
            {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.1, 0.1, 1],
                                                     "metallicFactor": 0}},
        ],
        "meshes": [
            {"name": "floor", "primitives": [
                {"attributes": {"POSITION": 0, "NORMAL": 2}, "indices": 3, "material": 0}]},
            {"name": "red", "primitives": [
                {"attributes": {"POSITION": 1, "NORMAL": 2}, "indices": 3, "material": 1}]},
        ],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "root", "children": [1, 2]},
                  {"name": "floor", "mesh": 0},
                  {"name": "red", "mesh": 1}],
    }


DOWN = [-math.sqrt(0.5), 0, 0, math.sqrt(0.5)]  # -90 deg about x: local -z -> world -y

data, views = buffer()
uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode()

lit = doc(data, views, uri)
lit["extensionsUsed"] = ["KHR_lights_punctual"]
lit["extensions"] = {"KHR_lights_punctual": {"lights": [
    {"name": "spot", "type": "spot", "intensity": 30,
     "spot": {"innerConeAngle": 0.15, "outerConeAngle": 0.25}},
    {"name": "bulb", "type": "point", "intensity": 2},
]}}
lit["cameras"] = [{"name": "top", "type": "perspective",
                   "perspective": {"yfov": math.radians(60), "aspectRatio": 1.5, "znear": 0.1}}]
lit["nodes"] += [
    {"name": "camera", "translation": [0, 5, 0], "rotation": DOWN, "camera": 0},
    {"name": "spot", "translation": [1.2, 3, 0], "rotation": DOWN,
     "extensions": {"KHR_lights_punctual": {"light": 0}}},
    {"name": "bulb", "translation": [0, 2, 0], "extensions": {"KHR_lights_punctual": {"light": 1}}},
]
lit["scenes"] = [{"nodes": [0, 3, 4, 5]}]
with open(os.path.join(HERE, "lit_model.gltf"), "w") as f:
    json.dump(lit, f, indent=1)
    f.write("\n")

framed = doc(data, views, None)
framed["nodes"][0]["translation"] = [10, 3, -4]
js = json.dumps(framed).encode()
js += b" " * (-len(js) % 4)
body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(data), 0x004E4942) + data
with open(os.path.join(HERE, "framed.glb"), "wb") as f:
    f.write(b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)

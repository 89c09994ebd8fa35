<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. Mitsuba's PLY bunny (with the vertex normals it
     computed) on a floor under the suite's sky, the map turned by 60° about y, on a checkerboard floor. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="45"/>
        <transform name="to_world">
            <lookat origin="0.8, 1.4, 4.2" target="0, 0.7, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
        <sampler type="independent">
            <integer name="sample_count" value="64"/>
        </sampler>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="../suite/sky.exr"/>
        <float name="scale" value="0.8"/>
        <transform name="to_world">
            <rotate y="1" angle="60"/>
        </transform>
    </emitter>

    <shape type="ply">
        <string name="filename" value="../../../assets/bunny.ply"/>
        <transform name="to_world">
            <scale value="2"/>
            <translate y="0.987"/>
        </transform>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.75, 0.6, 0.45"/>
            </bsdf>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale x="5" y="5"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <texture type="checkerboard" name="reflectance">
                <rgb name="color0" value="0.6"/>
                <rgb name="color1" value="0.25, 0.3, 0.35"/>
                <transform name="to_uv">
                    <scale x="4" y="4"/>
                </transform>
            </texture>
        </bsdf>
    </shape>
</scene>

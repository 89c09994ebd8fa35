<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. Mitsuba's cube, cylinder (open, from p0 to p1), disk
     and sphere placed by to_world and the OBJ bunny (no normals in the file), lit by a point
     and a directional light; a diagonal
     field of view on a wide film. -->
<scene version="3.0.0">
    <default name="warm" value="0.8, 0.5, 0.3"/>

    <integrator type="path">
        <integer name="max_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="50"/>
        <string name="fov_axis" value="diagonal"/>
        <transform name="to_world">
            <lookat origin="-1.5, 3, 6" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="80"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
        <sampler type="independent">
            <integer name="sample_count" value="64"/>
        </sampler>
    </sensor>

    <emitter type="point">
        <point name="position" value="2, 4, 3"/>
        <rgb name="intensity" value="30"/>
    </emitter>

    <emitter type="directional">
        <vector name="direction" value="-1, -2, -0.5"/>
        <rgb name="irradiance" value="0.6, 0.6, 0.7"/>
    </emitter>

    <shape type="cube">
        <transform name="to_world">
            <scale x="0.5" y="0.5" z="0.5"/>
            <rotate y="1" angle="30"/>
            <translate x="-1.2" y="0.5" z="0"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="$warm"/>
        </bsdf>
    </shape>

    <shape type="cylinder">
        <point name="p0" value="1.2, 0, -0.5"/>
        <point name="p1" value="1.2, 1.4, -0.5"/>
        <float name="radius" value="0.4"/>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.3, 0.6, 0.35"/>
            </bsdf>
        </bsdf>
    </shape>

    <shape type="sphere">
        <transform name="to_world">
            <scale value="0.45"/>
            <translate x="0.2" y="0.45" z="1.3"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.2, 0.3, 0.8"/>
        </bsdf>
    </shape>

    <!-- An OBJ without normals: both shade it with the vertex normals Mitsuba computes. -->
    <shape type="obj">
        <string name="filename" value="../../../assets/bunny.obj"/>
        <transform name="to_world">
            <scale value="0.16"/>
            <translate x="2.1" y="0" z="1.4"/>
        </transform>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.8"/>
            </bsdf>
        </bsdf>
    </shape>

    <shape type="disk">
        <transform name="to_world">
            <scale value="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6"/>
        </bsdf>
    </shape>
</scene>

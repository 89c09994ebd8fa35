<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. An orthographic camera whose to_world
     scales its view (x in [-2.5, 2.5] across a 64-pixel-wide film), a glass sphere and a
     matte cube on a floor under a point light and a sky. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="orthographic">
        <transform name="to_world">
            <scale x="2.5" y="2.5"/>
            <lookat origin="2, 3, 5" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.3, 0.35, 0.4"/>
    </emitter>

    <emitter type="point">
        <point name="position" value="-2, 4, 2"/>
        <rgb name="intensity" value="25, 22, 18"/>
    </emitter>

    <shape type="sphere">
        <point name="center" value="-0.6, 0.6, 0.3"/>
        <float name="radius" value="0.6"/>
        <bsdf type="dielectric">
            <string name="int_ior" value="water"/>
        </bsdf>
    </shape>

    <shape type="cube">
        <transform name="to_world">
            <scale value="0.45"/>
            <rotate y="1" angle="-20"/>
            <translate x="0.9" y="0.45" z="-0.4"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.2, 0.5, 0.7"/>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="6"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.55, 0.5, 0.45"/>
        </bsdf>
    </shape>
</scene>

<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. Mitsuba's `direct` integrator (emitter
     and BSDF samples under MIS, one bounce), which raycast renders as its path tracer at
     max_depth 2: a sphere and a floor under a small rectangle light and a dim sky. -->
<scene version="3.0.0">
    <integrator type="direct"/>

    <sensor type="perspective">
        <float name="fov" value="35"/>
        <string name="fov_axis" value="smaller"/>
        <transform name="to_world">
            <lookat origin="0, 2.5, 6" target="0, 0.6, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.1, 0.12, 0.15"/>
    </emitter>

    <shape type="sphere">
        <point name="center" value="0.3, 0.8, 0"/>
        <float name="radius" value="0.8"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.7, 0.2"/>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="6"/>
            <rotate x="1" angle="-90"/>
        </transform>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="0.5"/>
            <rotate x="1" angle="90"/>
            <translate x="-1.5" y="3" z="1"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="20, 18, 15"/>
        </emitter>
    </shape>
</scene>

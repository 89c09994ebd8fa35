<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. A spot light (cutoff 30°, beam 15°) from
     above and to the side onto a floor and a sphere: its fade over the band between the
     beam and the cutoff fills most of the image. -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="4"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="60"/>
        <transform name="to_world">
            <lookat origin="0, 6, 3" target="0, 0, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="64"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <!-- A dim sky, so the floor outside the cone is lit by more than rare bounces. -->
    <emitter type="constant">
        <rgb name="radiance" value="0.02"/>
    </emitter>

    <emitter type="spot">
        <transform name="to_world">
            <lookat origin="-1, 4, 0" target="0.5, 0, 0" up="0, 0, 1"/>
        </transform>
        <rgb name="intensity" value="40"/>
        <float name="cutoff_angle" value="30"/>
        <float name="beam_width" value="15"/>
    </emitter>

    <shape type="sphere">
        <point name="center" value="0.8, 0.5, 0.3"/>
        <float name="radius" value="0.5"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.3, 0.2"/>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="8"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6"/>
        </bsdf>
    </shape>
</scene>

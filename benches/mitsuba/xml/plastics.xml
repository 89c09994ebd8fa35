<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. Rough glass (GGX α 0.2, Mitsuba's default
     bk7), a plastic, a rough plastic and a nonlinear rough plastic sphere (Beckmann,
     Mitsuba's default distribution) on a matte floor under a rectangle light and a sky;
     behind them two upright panels turned away from the camera, which sees their back
     faces: a `twosided` rough plastic (lit) and a plain diffuse one (black from behind, as
     Mitsuba's one-sided BSDFs are). -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="10"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="60"/>
        <transform name="to_world">
            <lookat origin="0, 1.6, 5.2" target="0, 0.6, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="96"/>
            <integer name="height" value="48"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.3, 0.35, 0.4"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale x="1.5" y="1"/>
            <rotate x="1" angle="90"/>
            <translate x="1" y="4" z="2.5"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="8"/>
        </emitter>
    </shape>

    <shape type="sphere">
        <point name="center" value="-1.8, 0.55, 0.6"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughdielectric">
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.2"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="-0.6, 0.55, 0.6"/>
        <float name="radius" value="0.55"/>
        <bsdf type="plastic">
            <rgb name="diffuse_reflectance" value="0.6, 0.15, 0.1"/>
            <float name="int_ior" value="1.49"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="0.6, 0.55, 0.6"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughplastic">
            <rgb name="diffuse_reflectance" value="0.1, 0.3, 0.6"/>
            <float name="alpha" value="0.2"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="1.8, 0.55, 0.6"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughplastic">
            <rgb name="diffuse_reflectance" value="0.2, 0.5, 0.1"/>
            <float name="alpha" value="0.1"/>
            <boolean name="nonlinear" value="true"/>
        </bsdf>
    </shape>

    <!-- Mitsuba's rectangle faces +z; turned half a turn about y it faces away. -->
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.9" y="0.7"/>
            <rotate y="1" angle="180"/>
            <translate x="-1.1" y="1.2" z="-1.2"/>
        </transform>
        <bsdf type="twosided">
            <bsdf type="roughplastic">
                <rgb name="diffuse_reflectance" value="0.7, 0.6, 0.2"/>
                <float name="alpha" value="0.3"/>
            </bsdf>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.9" y="0.7"/>
            <rotate y="1" angle="180"/>
            <translate x="1.1" y="1.2" z="-1.2"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.7, 0.6, 0.2"/>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="8"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5"/>
        </bsdf>
    </shape>
</scene>

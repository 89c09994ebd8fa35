<?xml version="1.0" encoding="utf-8"?>
<!-- The same file goes to Mitsuba 3 (`mi.load_file`) and to raycast (`raycast render`):
     `benches/mitsuba/suite.py` in its XML mode. A row of metal spheres on a matte floor
     under a rectangle light and a sky: GGX gold (a named metal) at α 0.05, Beckmann copper
     at α 0.3, a rough conductor of given eta and k (α 0.15, Mitsuba's default distribution,
     Beckmann), smooth chrome dimmed by a specular_reflectance, and a perfect mirror
     (`material` none). -->
<scene version="3.0.0">
    <integrator type="path">
        <integer name="max_depth" value="8"/>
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
            <translate x="-1" y="4" z="1.5"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="8"/>
        </emitter>
    </shape>

    <shape type="sphere">
        <point name="center" value="-2.4, 0.55, 0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughconductor">
            <string name="material" value="Au"/>
            <string name="distribution" value="ggx"/>
            <float name="alpha" value="0.05"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="-1.2, 0.55, 0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughconductor">
            <string name="material" value="Cu"/>
            <string name="distribution" value="beckmann"/>
            <float name="alpha" value="0.3"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="0, 0.55, 0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="roughconductor">
            <rgb name="eta" value="0.2, 0.9, 1.1"/>
            <rgb name="k" value="3.9, 2.5, 2.3"/>
            <float name="alpha" value="0.15"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="1.2, 0.55, 0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="conductor">
            <string name="material" value="Cr"/>
            <rgb name="specular_reflectance" value="0.9, 0.8, 0.7"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" value="2.4, 0.55, 0"/>
        <float name="radius" value="0.55"/>
        <bsdf type="conductor">
            <string name="material" value="none"/>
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

<!-- The Mitsuba 3 twin of benches/mitsuba/pbrt/sky.pbrt. pbrt's left-handed camera is
     `scale x="-1"` before the `lookat`, its `fov` the shorter axis', its `maxdepth` 5 a
     `max_depth` of 6 (benches/mitsuba/pbrt/spheres.xml says why). The sky is the same
     function as the pbrt file's equal-area map, in the envmap's own lat-long layout
     (benches/mitsuba/suite.py `write_pbrt_skies`); pbrt's two-sided panel is two one-sided
     rectangles back to back, 10⁻³ apart, each facing out, with black BSDFs (raycast's
     emitters reflect nothing). -->
<scene version="3.0.0">
    <default name="width" value="96"/>
    <default name="height" value="64"/>
    <default name="spp" value="16"/>

    <integrator type="path">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="smaller"/>
        <transform name="to_world">
            <scale x="-1"/>
            <lookat origin="0, 2.2, 5.5" target="0, 0.5, 0" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$width"/>
            <integer name="height" value="$height"/>
            <rfilter type="box"/>
        </film>
    </sensor>

    <emitter type="envmap">
        <string name="filename" value="sky-lat-long.exr"/>
        <float name="scale" value="1.5"/>
    </emitter>

    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.4" y="0.5"/>
            <rotate y="1" angle="90"/>
            <translate x="0.0005" y="0.6"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="3, 2.5, 2"/>
        </emitter>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
    </shape>
    <shape type="rectangle">
        <transform name="to_world">
            <scale x="0.4" y="0.5"/>
            <rotate y="1" angle="-90"/>
            <translate x="-0.0005" y="0.6"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="3, 2.5, 2"/>
        </emitter>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0"/>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.5"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-1.1" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.3, 0.2"/>
        </bsdf>
    </shape>
    <shape type="sphere">
        <point name="center" x="1.1" y="0.5" z="0"/>
        <float name="radius" value="0.5"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.2, 0.4, 0.8"/>
        </bsdf>
    </shape>
</scene>

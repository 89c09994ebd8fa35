<!-- The Mitsuba 3 twin of scenes/pbrt/spheres.pbrt, for benches/mitsuba/pbrt_twin.py.
     pbrt's camera space is left-handed (image x along up × view): `scale x="-1"` before
     the `lookat` gives Mitsuba the same image. pbrt's `fov` spans the shorter image axis
     (`fov_axis="smaller"`); its `maxdepth` 5 counts bounces, Mitsuba's `max_depth` 6
     path segments. The light's BSDF is black: raycast's emitters reflect nothing. -->
<scene version="3.0.0">
    <default name="width" value="64"/>
    <default name="height" value="48"/>
    <default name="spp" value="4"/>

    <integrator type="path">
        <integer name="max_depth" value="6"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="smaller"/>
        <transform name="to_world">
            <scale x="-1"/>
            <lookat origin="0, 1.6, 5.5" target="0, 0.6, 0" up="0, 1, 0"/>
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

    <emitter type="constant">
        <rgb name="radiance" value="0.2, 0.25, 0.3"/>
    </emitter>

    <shape type="disk">
        <transform name="to_world">
            <scale value="0.8"/>
            <rotate x="1" angle="90"/>
            <translate y="3"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="6, 6, 6"/>
        </emitter>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0, 0, 0"/>
        </bsdf>
    </shape>

    <shape type="rectangle">
        <transform name="to_world">
            <scale value="4"/>
            <rotate x="1" angle="-90"/>
        </transform>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.6, 0.6, 0.6"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="-0.8" y="0.7" z="0"/>
        <float name="radius" value="0.7"/>
        <bsdf type="diffuse">
            <rgb name="reflectance" value="0.8, 0.2, 0.2"/>
        </bsdf>
    </shape>

    <shape type="sphere">
        <point name="center" x="0.9" y="0.6" z="-0.3"/>
        <float name="radius" value="0.6"/>
        <bsdf type="dielectric">
            <float name="int_ior" value="1.5"/>
            <float name="ext_ior" value="1.0"/>
        </bsdf>
    </shape>

    <bsdf type="diffuse" id="blue">
        <rgb name="reflectance" value="0.2, 0.3, 0.8"/>
    </bsdf>
    <shape type="sphere">
        <point name="center" x="1.6" y="0.25" z="0.8"/>
        <float name="radius" value="0.25"/>
        <ref id="blue"/>
    </shape>
    <shape type="sphere">
        <point name="center" x="-1.5" y="0.25" z="1.0"/>
        <float name="radius" value="0.25"/>
        <ref id="blue"/>
    </shape>
</scene>

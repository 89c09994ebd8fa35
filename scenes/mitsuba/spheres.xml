<?xml version="1.0" encoding="utf-8"?>
<!-- Mitsuba 3's own format: `raycast render scenes/mitsuba/spheres.xml` reads it, and
     spheres.toml beside it says the same in raycast's TOML (the two render the same
     pixels). A glass and a matte sphere on a floor under a rectangle light and a sky. -->
<scene version="3.0.0">
    <default name="spp" value="4"/>
    <default name="red" value="0.7, 0.15, 0.1"/>

    <integrator type="path">
        <integer name="max_depth" value="8"/>
        <integer name="rr_depth" value="5"/>
    </integrator>

    <sensor type="perspective">
        <float name="fov" value="40"/>
        <string name="fov_axis" value="y"/>
        <transform name="to_world">
            <lookat origin="0, 1, 6" target="0, 1, 0" up="0, 1, 0"/>
        </transform>
        <film type="hdrfilm">
            <integer name="width" value="48"/>
            <integer name="height" value="32"/>
            <rfilter type="box"/>
        </film>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
    </sensor>

    <emitter type="constant">
        <rgb name="radiance" value="0.4, 0.45, 0.5"/>
    </emitter>

    <bsdf type="twosided" id="red">
        <bsdf type="diffuse">
            <rgb name="reflectance" value="$red"/>
        </bsdf>
    </bsdf>

    <bsdf type="dielectric" id="glass">
        <float name="int_ior" value="1.5"/>
        <float name="ext_ior" value="1"/>
    </bsdf>

    <shape type="sphere">
        <point name="center" x="-1" y="0.7" z="0"/>
        <float name="radius" value="0.7"/>
        <ref id="glass"/>
    </shape>

    <shape type="sphere">
        <point name="center" value="1, 0.5, 0.5"/>
        <float name="radius" value="0.5"/>
        <ref id="red"/>
    </shape>

    <!-- The floor: the rectangle [-1, 1]² in z = 0 turned to face +y and scaled by 8. -->
    <shape type="rectangle">
        <transform name="to_world">
            <matrix value="8 0 0 0  0 0 8 0  0 -8 0 0  0 0 0 1"/>
        </transform>
        <bsdf type="twosided">
            <bsdf type="diffuse">
                <rgb name="reflectance" value="0.6"/>
            </bsdf>
        </bsdf>
    </shape>

    <!-- The light: facing down, 2 × 2, at y = 4. -->
    <shape type="rectangle">
        <transform name="to_world">
            <matrix value="1 0 0 0  0 0 -1 4  0 1 0 0  0 0 0 1"/>
        </transform>
        <emitter type="area">
            <rgb name="radiance" value="10"/>
        </emitter>
    </shape>
</scene>

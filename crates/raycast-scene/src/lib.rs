//! `raycast-scene` owns the scene description format (TOML or JSON, read with serde; Mitsuba 3
//! XML read into the same tables), its
//! compiler, and [`WorldBuilder`], which puts a world together from objects and materials
//! for the compiler and for scenes built in code: [`Scene::load`] substitutes the scene's variables, checks every key and value,
//! then builds exactly the structures the scene uses — a [`raycast_render::World`] over the
//! compiled [`Geometry`] (objects stored by kind under a top-level BVH; meshes loaded and
//! built once and shared; groups placed with their transforms composed once), materials,
//! lights, the film settings, and what each part cost ([`Component`]). Every mistake is a
//! [`SceneError`] that reads `FILE:LINE:COL: key `KEY`: problem`; nothing panics and nothing
//! is silently ignored. A key a table does not take is an error listing the keys that
//! table (for an object: its kind) takes, with the nearest as "did you mean"; a value of
//! the wrong type says what was expected in words ("expected a number").
//!
//! ```
//! use raycast_scene::Scene;
//!
//! let scene = Scene::parse(r#"
//!     [camera]
//!     eye = [0.0, 1.0, 5.0]
//!     look_at = [0.0, 0.0, 0.0]
//!
//!     [[object]]
//!     shape = "sphere"
//!     radius = 1.0
//! "#, "inline.toml", std::path::Path::new(".")).unwrap();
//! assert_eq!(scene.objects.len(), 1);
//! assert_eq!((scene.film.width, scene.film.height), (640, 480));
//!
//! let err = Scene::parse("[camera]\neye = [0, 1, 5]\nlook_at = [0, 0, 0]\nfov = 40\n", "bad.toml",
//!                        std::path::Path::new(".")).unwrap_err();
//! assert!(err.to_string().starts_with("bad.toml:4:1: key `camera.fov`: unknown field `fov`"));
//! ```
//!
//! # Features
//! Analytic shapes, meshes and rendering are always built. `obj`, `gltf` and `ply` (mesh
//! files of those formats), `csg` (`csg = "..."` nodes), `fluid` (`shape = "fluid"`), `exr`
//! (`[environment] map`) and `parallel` (threads for rendering, BVH builds and density
//! mapping) are features, all on by default. A scene that uses one this build lacks still
//! parses and gets a located error naming it: ``s.toml:8:9: key `object[1]`: fluid objects
//! need the `fluid` feature, which this build of raycast was compiled without (…)``.
//!
//! # Format
//! Keys marked *(required)* must be present; the others show their default. Numbers may be
//! written as integers or floats; vectors are arrays of three numbers; colours are linear
//! RGB and must not be negative; every number must be finite (`nan` and `inf` are errors).
//!
//! ## `[camera]` *(required)*
//! | key | meaning |
//! |---|---|
//! | `kind = "perspective"` | or `"orthographic"` |
//! | `eye` *(required)*, `look_at` *(required)*, `up = [0, 1, 0]` | the view (see `raycast-render`'s camera convention) |
//! | `fov_y = 40.0` | vertical field of view in degrees, in (0, 180); used by perspective cameras |
//! | `height` | full image height in world units, > 0; required by orthographic cameras |
//! | `mirror_x = false` | `true` mirrors the image left to right: its x axis runs along `up × view` (pbrt's left-handed camera space) instead of `view × up` |
//!
//! Each camera kind ignores the other's key (so one `[camera]` can carry both), but both
//! are checked.
//!
//! ## `[film]`
//! | key | meaning |
//! |---|---|
//! | `width = 640`, `height = 480` | image size in pixels, 1 to 16384 |
//! | `spp = 1` | samples per pixel, 1 to 65536; the first at the pixel centre |
//! | `exposure = 0.0` | PNG exposure in stops |
//! | `tonemap = "aces"` | PNG highlight curve: `"aces"` (filmic) or `"reinhard"` |
//!
//! ## `[render]`
//! | key | meaning |
//! |---|---|
//! | `integrator` | `"phong"` (lights and shadows), `"whitted"` (plus mirrors and glass), `"path"` (path tracing, its paths run in waves with the vertices in SIMD lanes), `"wavefront"` (the same as `"path"`), `"path_scalar"` (the same path tracer one path at a time: the same image bit for bit, the reference), `"normals"` or `"cast"` (debug views); without it `"phong"` when every material is Phong and nothing emits, else `"path"` |
//! | `max_depth = 8` | longest path for `whitted` and `path`, counted as Mitsuba 3 counts it (1: emitters seen directly, 2: direct lighting, …; `-1`: no limit) |
//! | `rr_depth = 5` | `path`: Russian roulette once this many bounces are done (default by `accuracy`: 1 `fast`, 5 `robust`, `max_depth` `exact`) |
//! | `accuracy = "robust"` | the speed/accuracy preset of the whole scene, `"fast"`, `"robust"` or `"exact"`: every object's default `accuracy`, the fluid's default `method`, the mesh BVH preset and `rr_depth` (the mapping table is `raycast_core::Accuracy`'s); `raycast render --accuracy` overrides it |
//! | `background = [0, 0, 0]` | radiance of rays that hit nothing (and, for `path`, a constant sky) when there is no `[environment]` |
//! | `ambient = [0.1, 0.1, 0.1]` | ambient light, scaled by each material's `ambient` |
//!
//! `[render] filter = "box"` picks the pixel filter: `"box"` or `"gaussian"` (σ = 0.5 pixel,
//! truncated at 1.5 pixels; see `raycast-render`'s render module).
//!
//! ## `[[light]]`
//! | key | meaning |
//! |---|---|
//! | `kind` *(required)* | `"point"`, `"spot"` or `"directional"` |
//! | `position` | point and spot lights *(required)*: where the light is |
//! | `direction` | directional and spot lights *(required)*: the direction the light travels |
//! | `intensity` *(required)* | point, spot: radiant intensity (falls off as 1/d²; a spot's on its axis); directional: irradiance |
//! | `cone_deg = 30`, `falloff_deg = 5` | spot lights: the cone's half-angle, and the band inside it over which the light fades out |
//! | `falloff = "smoothstep"` | spot lights: how it fades over that band, `"smoothstep"` (in the cosine of the angle off the axis) or `"linear"` (in the angle, as Mitsuba 3's `spot`) |
//!
//! ## `[environment]`
//! What rays leaving the scene see and, for `path`, light from every direction.
//! | key | meaning |
//! |---|---|
//! | `radiance` | a constant radiance; or |
//! | `map` | an equirectangular linear EXR map (relative to the scene file; `y` up, the image centre along `−z`), importance-sampled |
//! | `scale = 1.0` | multiplies either |
//! | `transform` | turns a `map`: `{ rotate_deg = [x, y, z] }` or `{ matrix = [16 numbers] }` (as an object's; a rotation, its translation ignored): the map's own direction `d` is seen along `R·d` |
//! | `layout = "lat_long"` | how a `map`'s texels cover the directions: `"lat_long"` (equirectangular, as above) or `"equal_area"` (pbrt-v4's equal-area octahedral square, Clarberg 2008: a square image, its centre along `+z`, its corners `−z`, the left and right edges towards `−x` and `+x`, the top and bottom rows towards `−y` and `+y`; every texel the same solid angle; `raycast_render::EnvLayout`) |
//!
//! ## `[[material]]`
//! | key | meaning |
//! |---|---|
//! | `name` *(required)* | unique; objects refer to it |
//! | `kind = "phong"` | `"phong"`, `"lambert"`, `"emissive"`, `"glass"`, `"mirror"`, `"conductor"`, `"rough_conductor"`, `"rough_glass"`, `"thin_glass"`, `"plastic"` or `"rough_plastic"`; each takes only its own keys below |
//! | `diffuse` | phong *(required)*: diffuse reflectance; lambert: albedo, each channel in [0, 1] (or `texture`); plastic, rough_plastic: the base's albedo, default `[0.5, 0.5, 0.5]` (or `texture`) |
//! | `ambient` = `diffuse` | phong: reflectance of the ambient light |
//! | `specular = [0, 0, 0]`, `shininess = 32.0` | phong: highlight colour and exponent (≥ 0); for `path` the energy-conserving modified Phong BRDF (`diffuse + specular` scaled to ≤ 1) |
//! | `texture` | lambert, plastic, rough_plastic: a PNG or JPEG (relative to the scene file; 8- or 16-bit sRGB, decoded to linear) whose texel at the surface uv is the albedo: bilinear between texel centres, repeating beyond `[0, 1]`, `v = 0` the bottom row |
//! | `checkerboard` | lambert, plastic, rough_plastic: instead of `diffuse` or `texture`: `{ color0 = [0.4, 0.4, 0.4], color1 = [0.2, 0.2, 0.2], scale = 1 }`, `scale` checker periods (pairs of unfiltered square cells) per unit of uv (a multiple of 0.5), `color0` in the cell at uv `(0, 0)` (Mitsuba's `checkerboard` with `to_uv` scaled by `scale`) |
//! | `radiance` | emissive *(required)*: radiance emitted from the front (normal) side; it reflects nothing |
//! | `two_sided = false` | emissive: `true` emits `radiance` from the back side too (light sampling and the rays that hit it both see both sides) |
//! | `ior` | glass *(required)*: index of refraction (> 0) |
//! | `absorption = [0, 0, 0]` | glass: Beer–Lambert absorption per unit length inside |
//! | `reflectance` | mirror *(required)*: reflectance, each channel in [0, 1] |
//! | `metal = "none"` | conductor, rough_conductor: a name of Mitsuba 3's conductor `material` list (`"Au"`, `"Ag"`, `"Cu"`, `"Al"`, `"Cr"`, …, every name in [`raycast_render::METALS`]; `"none"` a perfect reflector), or instead `eta` and `k` |
//! | `eta`, `k` | conductor, rough_conductor: the complex index `η + i k` per RGB channel, both given (instead of `metal`) |
//! | `specular = [1, 1, 1]` | conductor, rough_conductor, plastic, rough_plastic: a multiplier of the specular reflection (Mitsuba's `specular_reflectance`), each channel in [0, 1] |
//! | `alpha = 0.1` | rough_conductor, rough_glass, rough_plastic: the microfacet roughness α (> 0; Mitsuba's `alpha`; pbrt's `roughness` is α²) |
//! | `alpha_u`, `alpha_v` | rough_conductor, rough_glass: instead of `alpha`, anisotropic roughness along the shading frame's tangent and bitangent (both given) |
//! | `distribution = "ggx"` | rough_conductor, rough_glass, rough_plastic: the microfacet distribution; `"ggx"` (Trowbridge–Reitz) or `"beckmann"`, each sampled by visible normals |
//! | `ior` | glass, rough_glass, thin_glass *(required)*: index inside over outside (> 0; Mitsuba's `int_ior / ext_ior`); plastic, rough_plastic: the coating's, default 1.49 |
//! | `nonlinear = false` | plastic, rough_plastic: Mitsuba's `nonlinear` (internal bounces tint by the base colour each) |
//! | `two_sided = true` | lambert, conductor, rough_conductor, plastic, rough_plastic: `false` makes the back side black, as a Mitsuba BSDF without `twosided` |
//!
//! `conductor` is a smooth metal, `rough_conductor` a microfacet one (Mitsuba 3's `conductor`,
//! `roughconductor`); `rough_glass` a microfacet dielectric (`roughdielectric`); `thin_glass` a
//! thin pane (`thindielectric`); `plastic` and `rough_plastic` a diffuse base under a smooth
//! or microfacet dielectric coating, with Mitsuba 3's formulas (`plastic`, `roughplastic`);
//! `glass` is Mitsuba's `dielectric`. `whitted` traces the rough kinds in their smooth limit
//! and `phong` shows every non-Phong kind by its base colour ([`raycast_render::Material`]).
//!
//! An object with an emissive material is an area light when light sampling can aim at it:
//! a whole sphere, a disk, a quad, a cuboid or a mesh, placed by any transform, on its own
//! or as a member of a placed `[[group]]` ([`WorldBuilder`] makes the light from the built
//! object, with its material's radiance): `path` samples it with multiple importance
//! sampling, `phong` and `whitted` once per camera sample under the Phong model. Other
//! emissive shapes (and CSG trees) glow where rays find them but are not sampled.
//!
//! ## `[[object]]`
//! | key | meaning |
//! |---|---|
//! | `shape` *(required, or `csg`)* | one of the shapes below |
//! | `csg` | instead of `shape`: a CSG tree (see below) |
//! | `material` | a `[[material]]` name; without it a light grey matte (a mesh takes its file's materials) |
//! | `transform` | `{ translate = [..], rotate_deg = [x, y, z], scale = [..] }` (scale, then rotate about X, Y, Z, then translate; each part optional) or `{ matrix = [16 numbers, row-major] }`; must be invertible |
//! | `accuracy` | `"fast"`, `"robust"` or `"exact"` (meshes also take `"watertight"` = robust), default `[render] accuracy`; no effect on shapes with one method |
//!
//! Each shape takes only its own keys (in its own z-up frame; angles in degrees,
//! `phi = atan2(y, x)` in [0°, 360°), a point is kept when `phi ≤ phi_max`):
//!
//! | `shape` | keys (defaults) |
//! |---|---|
//! | `sphere` | `center = [0, 0, 0]`, `radius`, `z_min = -radius`, `z_max = radius`, `phi_max = 360` |
//! | `ellipsoid` | `radii` |
//! | `cylinder` | `radius`, `z_min`, `z_max`, `phi_max = 360`, `closed = false` |
//! | `cone` | `radius`, `height` (base at `z = 0`, apex at `z = height`), `z_min = 0`, `z_max = height` (a frustum below the apex), `phi_max = 360`, `closed = false` (caps at `z_min` and, for a frustum, `z_max`) |
//! | `paraboloid` | `radius`, `z_min = 0`, `z_max`, `phi_max = 360`, `closed = false` (a cap at `z_max`) |
//! | `hyperboloid` | `radii`, `sheets = 1`, `z_min`, `z_max`, `phi_max = 360` |
//! | `disk` | `radius`, `inner_radius = 0`, `height = 0`, `phi_max = 360` |
//! | `quad` | `corner`, `edge_u`, `edge_v`: the parallelogram `corner + u·edge_u + v·edge_v`, `u, v ∈ [0, 1]`, facing `edge_u × edge_v` (Mitsuba's `rectangle`; an area light when it emits) |
//! | `quadric` | `matrix` (16 numbers, symmetric, row-major), `bounds = { min, max }` |
//! | `cuboid` | `min`, `max` |
//! | `torus` | `major_radius`, `minor_radius` (about the z axis) |
//! | `implicit` | `expr` (in `x`, `y`, `z`), `bounds = { min, max }` |
//! | `parametric` | `x`, `y`, `z` (expressions in `u`, `v`), `u = [a, b]`, `v = [a, b]` |
//! | `plane` | `point`, `normal` |
//! | `mesh` | `path` (OBJ, glTF or PLY, relative to the scene file), `flip_normals = false` (reverse every triangle's winding, so the side it emits from and a one-sided material's front, and negate the file's normals), `face_normals = false` (ignore the file's vertex normals: shade with each triangle's own), `smooth_normals = false` (a mesh the file gives no vertex normals gets angle-weighted ones, Thürmer and Wüthrich 1998, as Mitsuba 3 computes them), `bvh` (the BVH build preset: `binned`, `binned_fast`, `high_quality` — triangles pre-split, for hair, wires and slivers: BENCHMARKS.md, "Pre-split triangles" — or obvhs' `fastest` … `very_slow`; by default the object's `accuracy` picks it) |
//! | `triangles` | a mesh in the scene itself: `positions = [[x, y, z], …]`, `indices = [[a, b, c], …]` (from 0), `normals` and `uvs = [[u, v], …]` (optional, one per position) |
//! | `fluid` | `particles` (VTK, BGEO, PLY or `x y z` text, relative to the scene file; or a frame pattern, below), `radius` (particle radius r), `cell_size = 0.5` (grid spacing, units of r), `kernel_radius = 4.0` (kernel support, units of r), `iso = 0.6` (fraction of the rest density), `volume = "sph"` (`"rest"` or `"sph"`), `method` (`"linear"`, `"neubauer"` (3 steps), `"cubic"`, `"marmitt"`; default by `accuracy`: `"neubauer"` for `fast`, else `"marmitt"`), `smooth_normals = false` |
//!
//! | `instance` | instead of `shape`: the name of a `[[group]]` to place here (with `transform`, no other key) |
//!
//! Object ids (the `object_id` AOV) are the objects' positions in the file, from 0.
//!
//! ## Frame sequences
//! A fluid's `particles` may name a sequence of files, one per frame, with a frame pattern
//! ([`frames`]): `particles = "frames/fluid_{:04}.bgeo"`. `{}` stands for the frame number
//! as written (`7`), `{:0N}` for the number zero-padded to at least `N` digits (`{:04}`:
//! `0007`; `N` from 1 to 20); `{{` and `}}` are literal braces, and any other brace
//! (`{:4}`, `{:x}`, `{frame}`) is an error at the key naming it and its byte. The scene is
//! compiled at [`Overrides::frame`] (`raycast render --frames`), or at frame 0 without
//! one, and [`Scene::frame`] says which. A frame whose file is missing or malformed is an
//! error at the key that names the frame and quotes the particle reader's own error:
//! ``seq.toml:53:13: key `object[1].particles`: frame 2: frames/fluid_0002.bgeo: No such
//! file or directory (os error 2)``. Each frame is a separate compile: nothing is kept
//! from one frame to the next.
//!
//! ## `[[group]]`: compound objects
//! ```toml
//! [[group]]
//! name = "pair"
//! objects = [
//!   { shape = "sphere", center = [-1.0, 0.0, 0.0], radius = 0.5, material = "red" },
//!   { shape = "sphere", center = [1.0, 0.0, 0.0], radius = 0.5, material = "red" },
//! ]
//!
//! [[object]]
//! instance = "pair"
//! transform = { translate = [0.0, 2.0, 0.0] }
//! ```
//! A group's `objects` are object tables (shapes, meshes, CSG trees, each with its own
//! `material` and `transform`) or `{ instance = "other", transform = … }`, to any depth; a
//! group that places itself through others is an error naming the cycle. Each
//! `[[object]]` that places a group is one object (one `object_id`); its members' transforms
//! are composed with the placement's at compile time, so a ray meets each member through one
//! transform, and a mesh file in a group placed many times is loaded and built once. The
//! members number their primitives one after another (`prim_id`: a mesh's triangles, a CSG
//! tree's leaves, one for other shapes). Groups no object places are still checked.
//!
//! ## `[vars]`: variables
//! `[vars]` defines values (`r = 1.0`, `tint = [0.8, 0.2, 0.2]`); a string that is exactly
//! `"$name"` anywhere in the file stands for that value (Mitsuba 3's convention), and
//! `raycast render -D name=value` sets or overrides one ([`Scene::load_with`]). The value is
//! checked where it lands; errors point at the `"$name"` and say so, and an undefined name is
//! an error.
//!
//! ## The JSON form
//! A file whose name ends in `.json` is the same scene written as JSON (RFC 8259), with the
//! same keys, values and checks: tables are objects, arrays of tables (`[[object]]`) are
//! arrays of objects, and `[vars]` is a `"vars"` object. `scenes/quadrics.json` is the twin
//! of `scenes/quadrics.toml`:
//! ```json
//! {
//!   "vars": {"r": 1.0},
//!   "camera": {"eye": [0.0, 1.0, 5.0], "look_at": [0.0, 0.0, 0.0]},
//!   "object": [
//!     {"shape": "sphere", "radius": "$r", "transform": {"translate": [0.0, 1.0, 0.0]}}
//!   ]
//! }
//! ```
//! Numbers keep their kind as written (`2` is an integer, `2.0` a float, as in TOML);
//! `null`, which TOML has no form of, a key given twice in one object, and what RFC 8259
//! lacks (comments, trailing commas, single-quoted strings) are errors.
//! Errors read as for TOML, with the line and column in the JSON file:
//! ``s.json:3:45: key `object[0].radius`: must be > 0 (got -1)``.
//!
//! ## CSG trees
//! An object (or an operand) with `csg = "union"`, `"intersection"` or `"difference"`
//! combines closed solids (see `raycast-csg` for the algorithm and the coincident-face
//! rule):
//! ```toml
//! [[object]]
//! csg = "difference"
//! material = "red"
//! transform = { rotate_deg = [0.0, 30.0, 0.0] }   # applies to the whole subtree
//! left = { shape = "cuboid", min = [-1.0, -1.0, -1.0], max = [1.0, 1.0, 1.0] }
//! right = { shape = "sphere", radius = 1.3, transform = { translate = [0.2, 0.0, 0.0] } }
//!
//! [[object]]
//! csg = "union"                                   # n-ary: `children` instead of left/right
//! children = [
//!   { shape = "sphere", radius = 0.5 },
//!   { csg = "intersection", left = { shape = "sphere", radius = 0.6 },
//!     right = { shape = "cuboid", min = [-0.5, -0.5, -0.5], max = [0.5, 0.5, 0.5] } },
//! ]
//! ```
//! | key | meaning |
//! |---|---|
//! | `left`, `right` | the two operands (a difference is `left` minus `right`), each an object table without `material` |
//! | `children` | instead of `left`/`right`: any number of operands (a difference is the first minus all the others) |
//! | `transform` | applies to the whole subtree; an operand's own `transform` applies first, then its node's |
//!
//! Operands must be closed solids: a sphere, ellipsoid, cuboid, torus, a closed cylinder,
//! cone or paraboloid without a `phi_max` cut, a closed mesh (edge-manifold and consistently
//! oriented), a fluid, or a `csg` node. Anything else is an error naming the operand's key
//! path (`object[0].right`). The top-level object's `material` colours the whole result; an
//! operand may not have one. The `object_id` AOV is the top-level object's index; `prim_id`
//! is the leaf's index in depth-first order (left before right, children in order; a
//! multi-part mesh leaf counts one per placement).
//!
//! A mesh file is loaded and its BVHs built once per accuracy, however many objects name
//! it (the objects share it through `Arc`). A file holding one mesh placed once (a plain
//! OBJ) becomes that mesh, and `prim_id` is its triangle index; a file with several meshes or
//! placements (OBJ groups, glTF nodes) becomes a two-level BVH
//! ([`raycast_mesh::InstanceSet`]) whose `prim_id` counts triangles across the placements in
//! order. An object's `material` applies to the whole file. Without one, each part takes
//! the material the file gives it (OBJ `usemtl` from its MTL library, the glTF primitive's
//! material), mapped to the closest Phong material: the base colour (MTL `Kd`, glTF
//! `baseColorFactor`) as ambient and diffuse reflectance, and the specular colour and
//! exponent (MTL `Ks`, `Ns`; for glTF the metallic workflow's `mix(0.04, base, metallic)`
//! and the exponent `2/α² − 2`, `α = roughness²`, of Walter et al. 2007 §5.2). The mesh
//! loaders hand over the file's own terms (`raycast_mesh::SurfaceMaterial`); this crate
//! decides what they mean. A base-colour image (MTL `map_Kd`, glTF `baseColorTexture`: a
//! file beside the MTL or glTF, a GLB buffer view or a `data:` URI) is loaded as the
//! `texture` key's images are and multiplies the base colour (MTL `Kd`, glTF
//! `baseColorFactor` multiply the map, as both specifications say), read at the mesh's uvs
//! in each format's convention (OBJ: `v = 0` at the bottom of the image; glTF: at the top).
//! A missing or undecodable image is an error naming it, the MTL or glTF file that names it
//! and the material. A part whose file material emits (MTL `Ke`, glTF `emissiveFactor`)
//! becomes an emissive material and an area light. Parts the file
//! leaves bare get the light grey matte; a colour that is negative or not finite is an error
//! naming the file and the material.
//!
//! # pbrt-v4 files
//! A file whose name ends in `.pbrt` is a pbrt-v4 scene (its file format: directives, and
//! parameter lists `"type name" [values]`), translated into the same scene as the TOML
//! form (the tree of the table's right column) and then checked and compiled as a TOML
//! file is, so every error is located `FILE:LINE:COL` at the pbrt directive or parameter,
//! in the included file when it came from one. `scenes/pbrt/spheres.pbrt` and its twin
//! `scenes/pbrt/spheres.toml` render the same pixels; `benches/mitsuba/suite.py --xml`
//! compares it and `benches/mitsuba/pbrt/sky.pbrt` with Mitsuba 3's renders of their XML
//! twins (BENCHMARKS.md). Everything not in the table — a
//! directive, a type, a parameter, a value such as a named or blackbody spectrum — is an
//! error naming it and saying it is unsupported:
//! ``t.pbrt:4:7: shape "curve" is unsupported (the supported: sphere, …)``.
//!
//! | pbrt-v4 | read as |
//! |---|---|
//! | `LookAt`, `Translate`, `Scale`, `Rotate`, `Transform`, `ConcatTransform` (column-major, as pbrt reads them), `Identity`, `CoordinateSystem`, `CoordSysTransform` (`"camera"` and `"world"` predefined) | the current transform, each composed on the right as pbrt does; objects get it as `transform = { matrix }` |
//! | `ReverseOrientation` | flips which side an emitter emits from (below); nothing else here has a side |
//! | `AttributeBegin`/`AttributeEnd`, `TransformBegin`/`TransformEnd` | push and pop the transform, material, area light and orientation (the transform only); unbalanced or unclosed is an error |
//! | `Camera "perspective"`: `fov = 90`, `lensradius = 0` (only), `focaldistance` (no effect) | `[camera]` from the camera transform: eye, view and up (the `LookAt`'s own numbers when the transform is one), `fov_y` = `fov` when the image is at least as wide as high, else `2·atan(tan(fov/2)·width/height)` (pbrt's `fov` spans the shorter axis); `mirror_x = true` unless the transform mirrors (`Scale -1 1 1` before `LookAt`): pbrt's camera space is left-handed, its image x axis `up × view` (pbrt-v4 `LookAt`), raycast's `view × up` |
//! | `Film "rgb"`: `xresolution = 1280`, `yresolution = 720`; `filename`, `diagonal`, `savefp16` ignored (the output is the command line's) | `[film] width`, `height` |
//! | `Sampler` (every pbrt-v4 kind): `pixelsamples = 16`; `"stratified"`: `xsamples·ysamples` (4·4) | `[film] spp` (raycast's own sample pattern) |
//! | `Integrator "path"` or `"volpath"` (no media here, so the same): `maxdepth = 5`; `lightsampler` ignored | `integrator = "path"`, `max_depth = maxdepth + 1`: pbrt counts bounces (0: emitters seen directly; pbrt-v4 `PathIntegrator::Li` stops when `depth++ == maxDepth` after adding emission), raycast path segments as Mitsuba does (1: emitters seen directly) |
//! | `PixelFilter "box"` (radius 0.5), `"gaussian"` (radius 1.5, σ 0.5); default gaussian | `[render] filter` |
//! | `ColorSpace "srgb"`, `Accelerator` (ignored: raycast builds its own) | — |
//! | `WorldBegin` | required, once; shapes, materials and lights only after it, camera and options only before |
//! | `Shape "sphere"`: `radius = 1`, `zmin`, `zmax`, `phimax` | `shape = "sphere"`, `radius`, `z_min`, `z_max`, `phi_max` |
//! | `Shape "cylinder"`: `radius = 1`, `zmin = -1`, `zmax = 1`, `phimax` | `shape = "cylinder"` (open, as pbrt's) |
//! | `Shape "disk"`: `radius = 1`, `innerradius`, `height`, `phimax` | `shape = "disk"` |
//! | `Shape "trianglemesh"`: `P`, `indices` (optional for one triangle), `N`, `uv` | `shape = "triangles"`: `positions`, `indices`, `normals`, `uvs` |
//! | `Shape "plymesh"`: `filename` | `shape = "mesh"`, `path` (relative to the main file's folder, as pbrt resolves it) |
//! | `Shape "bilinearmesh"`: `P`, `indices` (optional for one patch) | one `shape = "quad"` per patch `p00, p10, p01, p11`: corner `p00`, `edge_u = p10 − p00`, `edge_v = p01 − p00`; a patch that is not a flat parallelogram is an error |
//! | `Material`, `MakeNamedMaterial` (`string type`), `NamedMaterial` | `[[material]]` tables (anonymous ones named `#1`, `#2`, …); a shape without one gets pbrt's default, `diffuse` 0.5 (`#default`, lambert) |
//! | `"diffuse"`: `reflectance = 0.5` (rgb, or a `texture` naming an `imagemap`) | `lambert`: `diffuse`, or `texture` (the image file) |
//! | `"dielectric"`: `eta = 1.5` (a `float`, or a constant spectrum), `roughness`/`uroughness`/`vroughness = 0`, `remaproughness = true` | `glass`, `ior`; rough: `rough_glass`, `alpha` (or `alpha_u`, `alpha_v`) = √roughness when remapped (pbrt-v4 `RoughnessToAlpha`), smooth below α 10⁻³ as pbrt's `EffectivelySmooth` |
//! | `"thindielectric"`: `eta = 1.5` | `thin_glass`, `ior` |
//! | `"conductor"`: `eta`, `k` both `rgb`, or both named `"metal-X-eta"`/`"metal-X-k"` (X: Ag, Al, Au, Cu, MgO, TiO2; default Cu), roughness as dielectric's | `conductor` (`metal = "X"` or `eta`, `k`); rough: `rough_conductor` with `alpha` or `alpha_u`/`alpha_v` |
//! | `"coateddiffuse"`: `reflectance = 0.5`, `roughness = 0` (isotropic), `eta = 1.5`, `albedo = 0` (only); `thickness`, `g`, `maxdepth`, `nsamples` ignored | an approximation: `plastic` (`diffuse`, `ior`) or `rough_plastic` (plus `alpha`), Mitsuba 3's diffuse-under-a-dielectric model, not pbrt's stochastic layers |
//! | `"interface"` | no surface: its shapes are left out (there are no media to bound) |
//! | `Texture "name" "spectrum" "imagemap"`: `filename` | the image of a lambert `texture` (PNG or JPEG) |
//! | `AreaLightSource "diffuse"`: `L = [1, 1, 1]` (rgb), `scale = 1`, `twosided = false` | the shapes after it, in its attribute block, get an `emissive` material of radiance `L·scale` (it reflects nothing, where pbrt's shape also reflects by its material); it emits from the front: a sphere's or cylinder's outside, a disk's `+z`, a triangle's counter-clockwise side (pbrt's rules; `ReverseOrientation` flips a triangle's winding, a quad's edges and a disk's frame; an emitting sphere or cylinder facing inwards is an error); `twosided` true: `two_sided = true`, both sides emit (and no orientation matters); not inside `ObjectBegin` |
//! | `LightSource "point"`: `I = [1, 1, 1]`, `scale`, `from` | `kind = "point"`, `intensity = I·scale` at the transformed `from` |
//! | `LightSource "spot"`: `I`, `scale`, `from`, `to = [0, 0, 1]`, `coneangle = 30`, `conedelta = 5` | `kind = "spot"`, `cone_deg`, `falloff_deg` (pbrt-v4's smoothstep falloff, the same) |
//! | `LightSource "distant"`: `L`, `scale`, `from`, `to` | `kind = "directional"`, irradiance `L·scale` along `to − from` |
//! | `LightSource "infinite"`: `L`, `scale`; or `filename` (an EXR equal-area square map, pbrt-v4's `ImageInfiniteLight`), `scale`; `illuminance` and `portal` are errors | `[environment] radiance = L·scale`; or `map`, `layout = "equal_area"`, `scale`, `transform` = the CTM (a rotation: its translation ignored, anything else an error) |
//! | `ObjectBegin "name"` … `ObjectEnd`, `ObjectInstance "name"` | a `[[group]]` of the shapes in between (each with its transform at definition), an `instance` object placed by the transform at `ObjectInstance` |
//! | `Include "file"`, `Import "file"` | the file read in place (compressed `.gz` files are an error): an include shares the graphics state; an import (in the world only) starts from a copy of it and leaves it as it was, keeping what it defines (pbrt-v4's rule) |
//!
//! Colours (`rgb`) are taken as the renderer's linear RGB: pbrt-v4 normalises an RGB
//! emitter's spectrum to the colour space's illuminant, so its RGB film records `L` as
//! written. Quoted `"true"`/`"false"` are read as booleans, as pbrt-v4 does.
//!
//! # Mitsuba 3 XML
//! A file whose name ends in `.xml` is a Mitsuba 3 scene (Mitsuba 3 documentation, "File
//! format" and "Plugin reference"), read with `roxmltree` into the same tables as a TOML
//! file (`scenes/mitsuba/spheres.xml` and its twin `spheres.toml` render the same pixels).
//! `benches/mitsuba/suite.py --xml` renders the same XML file with Mitsuba and raycast and
//! compares them (BENCHMARKS.md). The subset read:
//!
//! | element | raycast reads | becomes |
//! |---|---|---|
//! | `<scene version>` | `2.x` or `3.x` (older versions name parameters differently: an error) | the scene |
//! | `<default name value>`, `$name` | `$name` anywhere in an attribute value, as Mitsuba substitutes it; `raycast render -D name=value` wins over a `<default>`; an undefined name is an error at it | |
//! | `<include filename>` | a file relative to the including one (its own relative paths too), up to 16 deep; its errors name it | its elements, in place |
//! | `<ref id>` | a BSDF or texture declared (with `id`) before it | that BSDF or texture |
//! | properties | `float`, `integer`, `boolean`, `string`, `rgb` (one value or three), `spectrum` (one value: a grey), `point`/`vector` (`x y z` or `value`), `transform` of `translate`, `rotate` (`x y z` or `value`, `angle`), `scale` (one value or three), `matrix` (16 or 9 numbers, row by row), `lookat` (`origin`, `target`, `up`), each applied after those before it | |
//! | sensor `perspective` | `fov` and `fov_axis` (`x`, `y`, `diagonal`, `smaller`, `larger`), or `focal_length` (default `50mm`, on Mitsuba's 36 × 24 mm film), `to_world` (looks along its `+z`, `+y` up, `+x` to the image's left; a mirroring one is an error), `near_clip`, `far_clip` (checked, not used) | `[camera]` with the vertical `fov_y` the film's aspect ratio gives |
//! | sensor `orthographic` | `to_world` (sees `x ∈ [−1, 1]` of its frame, scaled by it), `near_clip`, `far_clip` | `[camera] kind = "orthographic"`, `height` = 2·scale / aspect |
//! | film `hdrfilm` | `width = 768`, `height = 576`; `pixel_format`, `component_format`, `file_format` accepted (`-o` chooses the output) | `[film]` |
//! | rfilter | `box`; `gaussian` (the default; `stddev` 0.5 only; raycast's is cut at 1.5 pixels, Mitsuba's at 2) | `[render] filter` |
//! | sampler | `independent`, `stratified` (rounded up to a square count), `sample_count = 4` | `[film] spp` |
//! | integrator | `path` (`max_depth = -1`, `rr_depth = 5`, the default when there is none); `direct` (the path tracer at `max_depth = 2`: emitters seen, then direct light with MIS); `aov` (its nested integrator renders; `depth`, `geo_normal`, `shape_index`, `prim_index`, `albedo` are written by `raycast render --aov t,normal,object_id,prim_id,albedo`); `hide_emitters = false` | `[render]` |
//! | shape `sphere` | `center`, `radius = 1`, `to_world` | `sphere` |
//! | shape `rectangle` | `[−1, 1]²` in `z = 0`, normal `+z`; `to_world`, `flip_normals` | `quad` |
//! | shape `cube` | `[−1, 1]³`; `to_world` | `cuboid` |
//! | shape `disk` | unit disk in `z = 0`, normal `+z`; `to_world` | `disk` |
//! | shape `cylinder` | `p0 = (0, 0, 0)`, `p1 = (0, 0, 1)`, `radius = 1` (open); `to_world` | `cylinder` placed along `p0 → p1` |
//! | shape `obj`, `ply` | `filename`, `face_normals`, `flip_normals`, `to_world`; without `face_normals`, a mesh whose file has no normals is shaded with Mitsuba's computed ones | `mesh` with `path`, `flip_normals`, and `face_normals = true` or `smooth_normals = true` |
//! | a shape's BSDF | a nested `<bsdf>` or a `<ref>`; without one Mitsuba's default, a one-sided `diffuse` of 0.5 | its `material` |
//! | bsdf `diffuse` | `reflectance = 0.5` (a colour or a texture) | `lambert` |
//! | bsdf `dielectric`, `thindielectric`, `roughdielectric` | `int_ior = "bk7"`, `ext_ior = "air"` (numbers or Mitsuba's names: vacuum, helium, hydrogen, air, carbon dioxide, water, acetone, ethanol, carbon tetrachloride, glycerol, benzene, silicone oil, bromine, water ice, fused quartz, pyrex, acrylic glass, polypropylene, bk7, sodium chloride, amber, pet, diamond); rough: `alpha = 0.1` or `alpha_u`/`alpha_v`, `distribution = "beckmann"`, `sample_visible` | `glass`, `thin_glass`, `rough_glass` with `ior` = int / ext |
//! | bsdf `conductor`, `roughconductor` | `material = "none"` or `eta` and `k`, `specular_reflectance`; rough: as above | `conductor`, `rough_conductor` |
//! | bsdf `plastic`, `roughplastic` | `diffuse_reflectance = 0.5` (colour or texture), `specular_reflectance`, `int_ior = "polypropylene"`, `ext_ior = "air"`, `nonlinear`; rough: `alpha`, `distribution` | `plastic`, `rough_plastic` |
//! | bsdf `twosided` | one nested BSDF | that material with `two_sided = true`; a BSDF without it is one-sided (`two_sided = false`) |
//! | texture `bitmap` | `filename`, `filter_type = "bilinear"`, `wrap_mode = "repeat"` | the material's `texture` |
//! | texture `checkerboard` | `color0 = 0.4`, `color1 = 0.2`, `to_uv` (a `scale`, the same along u and v, a multiple of 0.5) | the material's `checkerboard` |
//! | emitter `area` (inside a shape) | `radiance = 1`, from the front side only | the shape's `emissive` material (which reflects nothing: the shape's BSDF is not used) |
//! | emitter `constant` | `radiance = 1` | `[environment] radiance` |
//! | emitter `envmap` | `filename` (EXR), `scale = 1`, `to_world` (a rotation) | `[environment] map`, `scale`, `transform` = `to_world` turned half a turn about `y` (Mitsuba's `u = 0` is along `−z`, raycast's image centre is) |
//! | emitter `point` | `position` or `to_world`, `intensity = 1` | `[[light]] kind = "point"` |
//! | emitter `directional` | `direction` or `to_world` (`+z`), `irradiance = 1` | `[[light]] kind = "directional"` |
//! | emitter `spot` | `to_world` (shines along `+z`), `intensity = 1`, `cutoff_angle = 20`, `beam_width = ¾ cutoff` | `[[light]] kind = "spot"`, `cone_deg` = cutoff, `falloff_deg` = cutoff − beam width, `falloff = "linear"` (in the angle, as Mitsuba fades) |
//!
//! Anything else (another plugin type or element, a parameter not listed, an attribute an
//! element does not take, a second sensor or environment) is an error at it, exit 2 from
//! `raycast render`: ``scene.xml:12:17: key `shape.type`: shape type "torus" is unsupported
//! (raycast reads sphere, rectangle, cube, disk, cylinder, obj, ply)``. The scene's tables go
//! through the same checks as a TOML file's, reported at the XML element or attribute they
//! came from (``scene.xml:14:36: key `object[0].radius`: must be > 0 (got -1)``), in the
//! included file when they came from one.
//!
//! # Model files as scenes
//! [`Scene::load_model`] (and `raycast render model.gltf`, `.glb` or `.obj`, and `raycast
//! info`) reads a model file as a whole scene: its meshes and materials exactly as one
//! `shape = "mesh"` object without a `material` key (above: file materials, textures,
//! emissive parts as area lights), and what a scene file would add, from the file:
//!
//! - **Camera**: the first camera a depth-first walk of the glTF scene's node tree meets,
//!   at its node's origin looking down the node's `−z` with its `+y` up; perspective
//!   `yfov` as `fov_y`; orthographic `2·ymag` as the image height. Without one (and for
//!   every OBJ file) a framing camera: perspective, `fov_y` = [`FRAMING_FOV_Y`] (40°),
//!   looking at the centre `c` of the model's world bounds from `c + d·`[`FRAMING_DIRECTION`]
//!   (normalised; in front along `+z`, a little right and above), `+y` up, at `d =`
//!   [`FRAMING_MARGIN`]` · r / sin(fov_y / 2)` with `r` half the bounds' diagonal: the
//!   bounding sphere fits the vertical field of view with 10% to spare, so the whole model
//!   is in any image at least as wide as it is high.
//! - **Film**: [`MODEL_WIDTH`] (640) pixels wide and 480 high, or as high as the camera's
//!   aspect ratio makes it (glTF `aspectRatio`, orthographic `xmag / ymag`); 1 sample per
//!   pixel, box filter, ACES tone map at exposure 0. `--width`, `--height`, `--spp`,
//!   `--integrator`, `--accuracy` override as for scene files.
//! - **Lights**: the file's `KHR_lights_punctual` lights at their nodes' origins, shining
//!   along the nodes' `−z`, with `color × intensity` as the render light's value: a point
//!   or spot light's candela (lm/sr) as its radiant intensity, a directional light's lux
//!   (lm/m²) as its irradiance, one photometric unit per radiometric unit (no 683 lm/W
//!   factor, as the Khronos glTF Sample Viewer and three.js use these numbers), so light
//!   falls off as `1/d²` from the file's values. A spot's cone is `outerConeAngle`, fading
//!   from `innerConeAngle` to it; `range` is ignored (the extension allows it). A file
//!   without punctual lights and without emissive materials gets the default rig: two
//!   directional lights fixed in the camera's frame (right, up, backwards), a key light
//!   ([`KEY_LIGHT`]: irradiance 0.8 from `(−0.6, 0.8, 1)`, up and left of the camera) and a
//!   fill light ([`FILL_LIGHT`]: 0.25 from `(0.8, 0.1, 1)`), so a model of any size is lit
//!   alike; with emissive materials and no punctual lights, the emitters are the only light.
//! - **Integrator**: the scene-file rule, `phong` when every material is Phong and nothing
//!   emits, else `path`; ambient 0.1, black background.
//!
//! A file that cannot be read, does not parse or holds no triangle mesh (an empty file)
//! is a [`SceneError::Model`] naming it: ``model.gltf: invalid glTF: …``. A glTF file is
//! parsed twice (once for its cameras and lights, once as the mesh object).

#[cfg(test)]
mod area_lights;
mod builder;
mod camera;
mod csg;
mod ctx;
mod desc;
mod error;
mod features;
mod film;

mod fluid;
pub mod frames;
mod geometry;
mod json;
mod kinds;
mod lights;
mod materials;
mod mesh;
mod mitsuba;
mod model;
mod objects;
mod pbrt;
mod scene;
mod shapes;
pub mod texture;
mod tree;
mod triangles;
mod vars;

pub use builder::WorldBuilder;
pub use error::SceneError;
pub use film::{FilmSettings, MAX_SIZE, MAX_SPP};
pub use geometry::{Component, Geometry, Object};
pub use model::{
    FILL_LIGHT, FRAMING_DIRECTION, FRAMING_FOV_Y, FRAMING_MARGIN, KEY_LIGHT, MODEL_WIDTH,
    is_model_file,
};
pub use objects::ObjectInfo;
pub use scene::{Overrides, Scene};

#[cfg(test)]
mod tests;

// Trace a raycast ray file with tinybvh's BVH8_CPU, single-threaded.
//
// Usage: target/tinybvh/trace MESH.obj RAYS.bin [--query closest|any] [--subdivide N]
//                             [--repeats R] [--build-repeats B] [--dump OUT.bin]
// (built by benches/tinybvh/build.sh). Prints the same `key value` lines as
// benches/embree/trace.py and `raycast bench trace`: build ms, Mrays/s (median of R timed
// passes after one warm-up pass), hits, mean t, bytes/tri. `--dump` writes one little-endian
// f32 per ray from the warm-up pass (closest: the hit t in the file's units, inf on a miss;
// any: 1 or 0), to find the rays on which two tracers disagree.
//
// Mesh: the OBJ's `v` and `f` lines (polygons as a fan from their first corner, negative
// indices relative to the end); `--subdivide N` repeats the midpoint split of
// crates/raycast-mesh/src/subdivide.rs (same new-vertex order, `(p + q) * 0.5` in f32, the
// same four triangles in the same order), so the triangles are the ones raycast traces.
//
// Rays: the file is raw little-endian f32, 8 per ray: ox oy oz tmin dx dy dz tmax (tmax may
// be inf), as `raycast bench rays` writes it; a ray covers o + t d for t in [tmin, tmax].
// tinybvh's rays start at t = 0 with a unit direction (its Ray constructor normalises; README.md
// beside this file), so each ray becomes origin o + tmin d, direction d / |d|
// (tinybvh_normalize, |d| by tinybvh_length), t range [0, (tmax - tmin) |d|] (inf becomes
// tinybvh's BVH_FAR). A hit's t goes back to the file's units as tmin + t / |d|. That
// conversion is done once, before timing, as raycast turns the file into its rays before
// timing. The timed loop fills a tinybvh::Ray per ray with what its constructor would set
// (origin, unit direction, tinybvh_rcp of it, t; the constructor's memset of the 128-byte
// struct and its re-normalisation left out) and calls BVH8_CPU::Intersect (closest) or
// BVH8_CPU::IsOccluded (any); the reciprocal is tinybvh's per-ray set-up, timed as raycast's
// per-ray set-up is.
//
// Build: BVH8_CPU::Build, tinybvh's default (BVH::BuildDefault = BuildAVX, an 8-bin SAH
// binned build, then collapsed to 8-wide with leaves of up to 4 triangles). BuildAVX spawns
// std::threads for subtrees above 2000 triangles down to depth 5 when the mesh has at least
// MT_BUILD_THRESHOLD (50000) triangles; under `taskset -c 0` they share one core. The
// fastest of --build-repeats fresh builds is reported (each a new BVH8_CPU).
#define TINYBVH_IMPLEMENTATION
#include "tiny_bvh.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace {

struct Vec3 {
    float x, y, z;
};

struct Mesh {
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;  // three per triangle
};

[[noreturn]] void fail(const std::string& msg) {
    std::fprintf(stderr, "error: %s\n", msg.c_str());
    std::exit(2);
}

// One OBJ face corner `i`, `i/t`, `i//n` or `i/t/n`: the position index, 0-based.
uint32_t corner(const std::string& tok, size_t nverts, const std::string& where) {
    const std::string head = tok.substr(0, tok.find('/'));
    char* end = nullptr;
    errno = 0;
    const long i = std::strtol(head.c_str(), &end, 10);
    if (head.empty() || *end != '\0' || errno != 0) fail(where + ": bad face index `" + tok + "`");
    const long k = i > 0 ? i - 1 : static_cast<long>(nverts) + i;
    if (i == 0 || k < 0 || k >= static_cast<long>(nverts))
        fail(where + ": face index " + head + " out of range (" + std::to_string(nverts) + " vertices so far)");
    return static_cast<uint32_t>(k);
}

Mesh load_obj(const std::string& path) {
    std::ifstream in(path);
    if (!in) fail("cannot read " + path);
    Mesh m;
    std::string line;
    for (size_t no = 1; std::getline(in, line); no++) {
        std::istringstream s(line);
        std::string kw;
        if (!(s >> kw)) continue;
        const std::string where = path + ":" + std::to_string(no);
        if (kw == "v") {
            Vec3 p;
            if (!(s >> p.x >> p.y >> p.z)) fail(where + ": a `v` line needs three numbers");
            m.positions.push_back(p);
        } else if (kw == "f") {
            std::vector<uint32_t> idx;
            for (std::string tok; s >> tok;) idx.push_back(corner(tok, m.positions.size(), where));
            if (idx.size() < 3) fail(where + ": a face needs at least three corners");
            for (size_t k = 1; k + 1 < idx.size(); k++) m.indices.insert(m.indices.end(), {idx[0], idx[k], idx[k + 1]});
        }
    }
    if (m.indices.empty()) fail(path + ": no faces");
    return m;
}

// The midpoint split of crates/raycast-mesh/src/subdivide.rs, `levels` times.
void subdivide(Mesh& m, uint32_t levels) {
    for (uint32_t l = 0; l < levels; l++) {
        std::unordered_map<uint64_t, uint32_t> mid;
        mid.reserve(m.indices.size() * 3 / 2);
        std::vector<uint32_t> out;
        out.reserve(m.indices.size() * 4);
        auto midpoint = [&](uint32_t p, uint32_t q) {
            const uint64_t key = (uint64_t(std::min(p, q)) << 32) | std::max(p, q);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            const Vec3 a = m.positions[p], b = m.positions[q];
            m.positions.push_back({(a.x + b.x) * 0.5f, (a.y + b.y) * 0.5f, (a.z + b.z) * 0.5f});
            const uint32_t i = static_cast<uint32_t>(m.positions.size() - 1);
            mid.emplace(key, i);
            return i;
        };
        for (size_t t = 0; t < m.indices.size(); t += 3) {
            const uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
            const uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
            out.insert(out.end(), {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca});
        }
        m.indices = std::move(out);
    }
}

// A file ray in tinybvh's convention (start at 0), plus what maps its t back.
struct Prepared {
    tinybvh::bvhvec3 origin;  // o + tmin d
    tinybvh::bvhvec3 dir;     // d / |d|
    float tmax;               // (tmax - tmin) |d|, at most BVH_FAR
    float tmin;               // the file's tmin
    float len;                // |d| (tinybvh_length)
};

std::vector<Prepared> load_rays(const std::string& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) fail("cannot read " + path);
    const std::streamoff bytes = in.tellg();
    if (bytes % 32 != 0)
        fail(path + ": " + std::to_string(bytes) + " bytes is not a whole number of 32-byte rays");
    std::vector<float> f(static_cast<size_t>(bytes) / 4);
    in.seekg(0);
    if (!in.read(reinterpret_cast<char*>(f.data()), bytes)) fail("cannot read " + path);
    // The file is little-endian; so is every machine this header's AVX2 path runs on.
    std::vector<Prepared> rays(f.size() / 8);
    for (size_t i = 0; i < rays.size(); i++) {
        const float* r = &f[8 * i];
        const tinybvh::bvhvec3 o(r[0], r[1], r[2]), d(r[4], r[5], r[6]);
        const float tmin = r[3], tmax = r[7], len = tinybvh::tinybvh_length(d);
        if (!(len > 0) || !std::isfinite(len) || std::isnan(tmin) || std::isnan(tmax) || !std::isfinite(tmin))
            fail(path + ": ray " + std::to_string(i) + " has a zero or non-finite direction or t range");
        const float span = (tmax - tmin) * len;
        rays[i] = {o + tmin * d, tinybvh::tinybvh_normalize(d), std::min(span, BVH_FAR), tmin, len};
    }
    return rays;
}

struct Args {
    std::string mesh, rays, query = "closest", dump;
    uint32_t subdivide = 0, repeats = 5, build_repeats = 1;
};

uint32_t count_arg(const char* flag, const char* v) {
    char* end = nullptr;
    const long n = std::strtol(v, &end, 10);
    if (*v == '\0' || *end != '\0' || n < 0 || n > 1000000) fail(std::string(flag) + ": bad count `" + v + "`");
    return static_cast<uint32_t>(n);
}

Args parse(int argc, char** argv) {
    Args a;
    std::vector<std::string> pos;
    for (int i = 1; i < argc; i++) {
        const std::string k = argv[i];
        const bool has = i + 1 < argc;
        if (k == "--query" && has) a.query = argv[++i];
        else if (k == "--subdivide" && has) a.subdivide = count_arg("--subdivide", argv[++i]);
        else if (k == "--repeats" && has) a.repeats = count_arg("--repeats", argv[++i]);
        else if (k == "--build-repeats" && has) a.build_repeats = count_arg("--build-repeats", argv[++i]);
        else if (k == "--dump" && has) a.dump = argv[++i];
        else if (k.rfind("--", 0) == 0) fail("unknown or incomplete option `" + k + "`");
        else pos.push_back(k);
    }
    if (pos.size() != 2)
        fail("usage: trace MESH.obj RAYS.bin [--query closest|any] [--subdivide N] [--repeats R] [--build-repeats B] [--dump OUT.bin]");
    if (a.query != "closest" && a.query != "any") fail("--query: expected closest or any, got `" + a.query + "`");
    if (a.repeats == 0) fail("--repeats must be at least 1");
    a.mesh = pos[0], a.rays = pos[1];
    return a;
}

double now_ms() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int main(int argc, char** argv) {
    const Args a = parse(argc, argv);
    Mesh mesh = load_obj(a.mesh);
    subdivide(mesh, a.subdivide);
    const uint32_t tris = static_cast<uint32_t>(mesh.indices.size() / 3);
    // tinybvh's plain input: three bvhvec4 corners per triangle (the fourth float unused).
    std::vector<tinybvh::bvhvec4> soup(size_t(tris) * 3);
    for (size_t i = 0; i < soup.size(); i++) {
        const Vec3 p = mesh.positions[mesh.indices[i]];
        soup[i] = tinybvh::bvhvec4(p.x, p.y, p.z, 0.0f);
    }
    const std::vector<Prepared> rays = load_rays(a.rays);

    double build_ms = INFINITY;
    std::unique_ptr<tinybvh::BVH8_CPU> bvh;
    for (uint32_t b = 0; b < std::max(a.build_repeats, 1u); b++) {
        auto fresh = std::make_unique<tinybvh::BVH8_CPU>();
        const double t0 = now_ms();
        fresh->Build(soup.data(), tris);
        build_ms = std::min(build_ms, now_ms() - t0);
        bvh = std::move(fresh);
    }

    const bool closest = a.query == "closest";
    // One pass: the hit count and (closest hit) the sum of hit t in the file's units.
    // One pass: the hit count and (closest hit) the sum of hit t in the file's units; `out`,
    // when given, gets each ray's result (see --dump).
    auto pass = [&](bool sum, float* out) {
        size_t hits = 0;
        double sum_t = 0.0;
        for (size_t i = 0; i < rays.size(); i++) {
            const Prepared& p = rays[i];
            tinybvh::Ray ray;  // mask and instIdx take their defaults; the rest is set here
            ray.O = p.origin, ray.D = p.dir, ray.rD = tinybvh::tinybvh_rcp(p.dir), ray.hit.t = p.tmax;
            if (closest) {
                bvh->Intersect(ray);
                if (ray.hit.t < p.tmax) {
                    hits++;
                    if (sum || out) {
                        const double t = double(p.tmin) + double(ray.hit.t) / double(p.len);
                        if (sum) sum_t += t;
                        if (out) out[i] = float(t);
                    }
                } else if (out) {
                    out[i] = INFINITY;
                }
            } else {
                const bool hit = bvh->IsOccluded(ray);
                hits += hit;
                if (out) out[i] = hit ? 1.0f : 0.0f;
            }
        }
        return std::make_pair(hits, sum_t);
    };
    std::vector<float> dump(a.dump.empty() ? 0 : rays.size());
    const auto [hits, sum_t] = pass(true, a.dump.empty() ? nullptr : dump.data());  // warm-up, and the counts
    if (!a.dump.empty()) {
        std::ofstream o(a.dump, std::ios::binary);
        if (!o.write(reinterpret_cast<const char*>(dump.data()), std::streamsize(dump.size() * 4)))
            fail("cannot write " + a.dump);
    }
    std::vector<double> rates;
    for (uint32_t r = 0; r < a.repeats; r++) {
        const double t0 = now_ms();
        const size_t h = pass(false, nullptr).first;
        rates.push_back(double(rays.size()) / ((now_ms() - t0) * 1e-3) / 1e6);
        if (h != hits) fail("hit count changed between passes");
    }
    std::sort(rates.begin(), rates.end());
    const bool threaded = tris >= MT_BUILD_THRESHOLD;
    std::printf("mesh        %s (%u triangles)\n", a.mesh.c_str(), tris);
    std::printf("build       %.1f ms (tinybvh %d.%d.%d BVH8_CPU::Build: BuildAVX, %s)\n", build_ms,
                TINY_BVH_VERSION_MAJOR, TINY_BVH_VERSION_MINOR, TINY_BVH_VERSION_SUB,
                threaded ? "std::thread per subtree" : "one thread");
    std::printf("rays        %zu (%s, 1 thread, %u repeats)\n", rays.size(), a.query.c_str(), a.repeats);
    std::printf("Mrays/s     %.3f (median; min %.3f, max %.3f)\n", rates[rates.size() / 2], rates.front(),
                rates.back());
    std::printf("hits        %zu\n", hits);
    if (closest && hits > 0) std::printf("mean t      %.6f\n", sum_t / double(hits));
    else std::printf("mean t      -\n");
    std::printf("bytes/tri   %.1f (BVH8_CPU nodes and leaves)\n", double(bvh->usedBlocks) * 64.0 / double(tris));
    return 0;
}

#version 460
// Ground-truth-based ambient occlusion (Jimenez et al. 2016) on vkao's two-layer ND-buffer, as
// a second local term beside the paper's: per pixel, `slices` screen-space directions rotated
// per pixel; along each, `steps` taps on both sides out to the projection of r_far. Occlusion
// is kept per slice as a bit mask of angular sectors (after Therrien et al. 2023, "visibility
// bitmask"), so that each tap occludes an *interval* of directions rather than everything below
// its horizon:
//   thickness layers: the tap's front point to its back point (the nearest back face behind it,
//                     from the ND-buffer's second layer): a thin pole occludes only its own
//                     width, and the free space behind it stays open (no halo);
//   thickness none:   the front point to the slice's end, i.e. infinitely thick (classic GTAO);
//   thickness narrow: layers for a thin tap that is also narrow on screen (a pole, a slat: free
//                     space behind it), none for the rest (a sheet's hidden part is out of the
//                     taps' sight, and solid behind is the better guess; see narrow_on_screen).
// A tap without a back layer (a single-sided sheet, the ground) is infinitely thick either way.
// A tap whose front point lies beyond r_far still occludes with its measured stretch (front to
// back layer) where that reaches into the r_far sphere: the hidden underside of an overhang.
// The visible sectors are integrated in closed form against the cosine lobe of the projected
// normal (the GTAO slice integral), and accessibility is visible / total over all slices.
// Taps per pixel: 2 · slices · steps texel fetches of 16 bytes (both layers in one texel), the
// same budget as the paper's pass at max_samples = 2 · slices · steps (more slices where the
// r_far disc is too small for the denoise to filter at full width: `pixel_slices`); after the taps, more
// fetches for the few taps that need them (the narrow test's four, the peeled layers' one,
// the crossing search's).
#include "frame.glsl"
#include "nd_encoding.glsl"
#include "fast_math.glsl"

layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_GTAO_ND_LAYERS) uniform usampler2D nd_layers;
// The same image with all its levels: the pyramid (nd_pyramid.glsl).
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_GTAO_ND_PYRAMID) uniform usampler2D nd_pyramid;
// `--gtao-peel on`: the linear depths of the peeled pair of layers (src/passes/nd_peel.rs),
// the next solid behind the first along the ray, its front (.x) and back (.y) faces. Read at
// level 0 even where the tap reads the pyramid: another real solid at that pixel either way.
layout(set = VKAO_SET_PASS, binding = VKAO_BINDING_GTAO_ND_PEEL) uniform sampler2D nd_peel;

// Mirrors `GtaoConstants` in src/passes/gtao.rs.
layout(push_constant) uniform GtaoConstants {
    float r_far;
    float pixel_focal;  // pixels per world unit at view depth 1
    uint slices;
    uint steps;          // per side: VKAO_GTAO_STEPS
    uint use_mips;       // 1: far taps read the ND-buffer pyramid
    // `--pattern-seed`: where the per-pixel noise is read, pixels (0 for seed 1). Two scalars,
    // not a uvec2, which std430 would align to 8 bytes.
    uint noise_shift_x;
    uint noise_shift_y;
    // `--gtao-slice-boost`: the most slices a pixel takes (`gtao_max_slices` in
    // src/passes/gtao.rs), and the disc radius from which it takes only `slices`, where the
    // denoise filters at its full width (see `pixel_slices`).
    uint max_slices;
    float full_filter_disc_px;
} params;

// The modes are specialisation constants, one pipeline per setting, so that each carries only
// its own code: a SIMD rasteriser such as lavapipe runs every branch of a tap for the group of
// pixels whether or not a pixel takes it, so code behind a push-constant switch costs nearly
// as much off as on (measured when they were push constants: the crossing search 1.8x the
// pass, the narrow test under layer thickness 1.4x).
// `--gtao-crossing`: refine_crossing between a tap within r_far and one beyond.
layout(constant_id = 0) const bool CROSSING = true;
// `--gtao-thickness`: VKAO_GTAO_THICKNESS_LAYERS, _NONE or _NARROW.
layout(constant_id = 1) const uint THICKNESS = VKAO_GTAO_THICKNESS_NARROW;
// `--gtao-peel`: the taps also read the peeled pair of layers and occlude with the next solid
// behind the first.
layout(constant_id = 2) const bool PEEL = true;

#include "nd_pyramid.glsl"

layout(location = 0) out float out_accessibility;

const float PI = VKAO_PI;
const uint SECTORS = 32u;
// Taps sit at 1 + (radius − 1)·t^e pixels, t = (j + jitter)/steps: the first always one pixel
// out (a contact crease is seldom wider), the rest spread nearly evenly out to r_far. Chosen on
// the evaluation suite's tuning cases among e = 1, 1.25, 1.5, 2 (quadratic, clamped to one
// pixel, as before) and 3: nearer taps (larger e) miss the wider occluders of close-ups and
// rooms, even ones miss contact creases. e = 1.25 is written t·√√t (no pow per tap).

// Where a pixel's taps lie along every slice and side (see the exponent's note above).
struct TapSpacing {
    float jitter;     // the pixel's shift of the first tap, 0..1 of a step
    float radius_px;  // r_far's projection at the receiver, pixels
};

// Offset of tap j, pixels: 1 + (radius − 1)·t^1.25, t = (j + jitter)/steps.
float tap_offset(TapSpacing spacing, uint j) {
    float t = (float(j) + spacing.jitter) / float(params.steps);
    return 1.0 + max(spacing.radius_px - 1.0, 0.0) * (t * sqrt(sqrt(t)));
}

// The pixel's tap offsets, tap_offset(j) for j < steps: every slice and side takes its taps at
// the same offsets, computed once per pixel (in `main`) and read here by the tests after the
// taps, rather than computed again there (a division and two square roots a tap).
float tap_offsets[VKAO_GTAO_STEPS];

// A slice's taps numbered as bits, for the tests run after its taps: tap j on the side opposite
// the slice's direction is bit j, on its side bit steps + j.
uint tap_bit(int side, uint j) {
    return (side > 0 ? params.steps : 0u) + j;
}

// The pixel of the tap numbered `bit` (see `tap_bit`) of the slice through `pixel` along dir2.
ivec2 tap_bit_pixel(uint bit, ivec2 pixel, vec2 dir2) {
    bool positive_side = bit >= params.steps;
    float offset_px = tap_offsets[positive_side ? bit - params.steps : bit];
    return pixel + ivec2(round((positive_side ? dir2 : -dir2) * offset_px));
}

float gradient_noise(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// Sets the sectors between angles a and b (any order), angles measured from the start of the
// valid range, which spans π.
uint sector_bits(float a, float b) {
    // Multiplied by 1/π rather than divided: a SIMD division costs many multiplications, and
    // this runs for every tap.
    float lo = clamp(min(a, b) * (1.0 / PI), 0.0, 1.0);
    float hi = clamp(max(a, b) * (1.0 / PI), 0.0, 1.0);
    uint first = uint(lo * float(SECTORS));
    uint last = uint(ceil(hi * float(SECTORS)));
    if (last <= first) return 0u;
    uint count = min(last, SECTORS) - first;
    uint run = count >= 32u ? 0xFFFFFFFFu : ((1u << count) - 1u);
    return run << first;
}

// ∫ cos(θ − n)·sin θ dθ, the antiderivative of the slice integrand on θ ≥ 0 (0 at θ = 0), from
// θ and its sine and cosine: ½·cos n·sin²θ + ½·sin n·(θ − sin θ·cos θ).
float arc_antiderivative(float theta, vec2 sin_cos, float cos_n, float sin_n) {
    float s = sin_cos.x;
    return 0.5 * cos_n * s * s + 0.5 * sin_n * (theta - s * sin_cos.y);
}

// ∫ from a to b (a ≤ b, inside the normal's half-circle) of cos(θ − n)·|sin θ| dθ: the GTAO
// slice integrand. |sin θ| changes sign at θ = 0, so an interval across it is split there.
float arc_integral(float a, vec2 sin_cos_a, float b, vec2 sin_cos_b, float cos_n, float sin_n) {
    float fa = arc_antiderivative(a, sin_cos_a, cos_n, sin_n);
    float fb = arc_antiderivative(b, sin_cos_b, cos_n, sin_n);
    if (b <= 0.0) return fa - fb;
    if (a >= 0.0) return fb - fa;
    return fa + fb;
}

// cos and sin of π·k/SECTORS for k = 0..SECTORS: the sectors' bounds measured from the start of
// the half-circle. The integration takes each bound's sine and cosine from these and the
// start's (a rotation), not from sin() per bound: on a software rasteriser a sine costs more
// than the rest of a bound's integral.
const vec2 SECTOR_BOUND_COS_SIN[33] = vec2[33](
    vec2(1.000000000, 0.000000000),
    vec2(0.995184727, 0.098017140),
    vec2(0.980785280, 0.195090322),
    vec2(0.956940336, 0.290284677),
    vec2(0.923879533, 0.382683432),
    vec2(0.881921264, 0.471396737),
    vec2(0.831469612, 0.555570233),
    vec2(0.773010453, 0.634393284),
    vec2(0.707106781, 0.707106781),
    vec2(0.634393284, 0.773010453),
    vec2(0.555570233, 0.831469612),
    vec2(0.471396737, 0.881921264),
    vec2(0.382683432, 0.923879533),
    vec2(0.290284677, 0.956940336),
    vec2(0.195090322, 0.980785280),
    vec2(0.098017140, 0.995184727),
    vec2(0.000000000, 1.000000000),
    vec2(-0.098017140, 0.995184727),
    vec2(-0.195090322, 0.980785280),
    vec2(-0.290284677, 0.956940336),
    vec2(-0.382683432, 0.923879533),
    vec2(-0.471396737, 0.881921264),
    vec2(-0.555570233, 0.831469612),
    vec2(-0.634393284, 0.773010453),
    vec2(-0.707106781, 0.707106781),
    vec2(-0.773010453, 0.634393284),
    vec2(-0.831469612, 0.555570233),
    vec2(-0.881921264, 0.471396737),
    vec2(-0.923879533, 0.382683432),
    vec2(-0.956940336, 0.290284677),
    vec2(-0.980785280, 0.195090322),
    vec2(-0.995184727, 0.098017140),
    vec2(-1.000000000, 0.000000000)
);

// The GTAO slice integral over the whole half-circle [n − π/2, n + π/2], in closed form:
// cos n + n·sin n where the half-circle holds the view direction (|n| ≤ π/2), π/2·|sin n| past it.
float half_circle_integral(float normal_angle, float cos_n, float sin_n) {
    return abs(normal_angle) <= 0.5 * PI ? cos_n + normal_angle * sin_n : 0.5 * PI * abs(sin_n);
}

// How far apart two points `spacing_px` pixels apart on screen, at view depth `depth`, may lie
// and still be taken for one continuous surface: a few times that spacing in the world (a
// surface seen at a grazing angle stretches it). Shared by the joins of consecutive taps and
// the narrow test.
float continuous_reach(float spacing_px, float depth) {
    // The division is of push constants alone: once per draw, not per tap.
    return spacing_px * depth * (3.0 / params.pixel_focal);
}

float r_far_squared() {
    return params.r_far * params.r_far;
}

// The point at `depth` on pixel q's camera ray, relative to the receiver p (view space).
vec3 offset_from(vec3 p, ivec2 q, float depth) {
    return frame_pixel_ray(q) * depth - p;
}

// Whether the point at `offset` from the receiver lies within 2° of its tangent plane (normal
// n): the receiver's own surface, which occludes nothing.
bool on_tangent_plane(vec3 offset, vec3 n) {
    // dot(offset, n) < 0.035·|offset|, squared: no square root per tap.
    float height = dot(offset, n);
    return height < 0.0 || height * height < (0.035 * 0.035) * dot(offset, offset);
}

// Whether the surface at tap q (its front point `front`, relative to the receiver p) is narrow on
// screen: along the slice's direction or across it, both neighbours `width` pixels away are off
// its surface (nothing there, or farther from its front point than `continuous_reach`). A pole
// or a slat is narrow one way or the other, whatever the slice; a shelf board, a
// wall or a table top is not, and what of it the camera cannot see (its hidden continuation to
// the wall it meets, the underside over the receiver) is better taken as solid than as the thin
// stretch between its two layers. Two fetches per axis.
bool narrow_on_screen(ivec2 q, vec3 front, vec3 p, float front_depth, vec2 slice_direction, float width) {
    ivec2 last = ivec2(frame.viewport.xy) - 1;
    float reach = continuous_reach(width, front_depth);
    vec2 axes[2] = vec2[2](slice_direction, vec2(-slice_direction.y, slice_direction.x));
    for (int a = 0; a < 2; ++a) {
        int off_surface = 0;
        for (int side = -1; side <= 1; side += 2) {
            ivec2 r = clamp(q + ivec2(round(axes[a] * (width * float(side)))), ivec2(0), last);
            float depth = nd_depth(texelFetch(nd_layers, r, 0).xy);
            vec3 gap = offset_from(p, r, depth) - front;
            if (depth <= 0.0 || dot(gap, gap) > reach * reach) off_surface += 1;
        }
        if (off_surface == 2) return true;
    }
    return false;
}

// The receiver and one slice through it, as every tap of the slice is measured.
struct Slice {
    ivec2 pixel;     // the receiver's pixel
    vec3 p;          // the receiver, view space
    vec3 n;          // its normal
    vec3 v;          // toward the camera from p
    vec3 ortho;      // the slice's screen direction, made orthogonal to v (view space)
    float start;     // angle of the valid half-circle's start, from v toward ortho
    vec2 direction;  // the slice's direction on screen, this side (pixels)
};

// The angle in the slice's plane of the point `offset` from the receiver: from v, positive
// toward `ortho` (the sectors' angles, before the half-circle's start is taken off).
float slice_angle(Slice slice, vec3 offset) {
    return fast_atan2(dot(offset, slice.ortho), dot(offset, slice.v));
}

// The angles of two points, with one division for both (`fast_atan2_pair`).
vec2 slice_angles(Slice slice, vec3 a, vec3 b) {
    return fast_atan2_pair(vec2(dot(a, slice.ortho), dot(b, slice.ortho)), vec2(dot(a, slice.v), dot(b, slice.v)));
}

// The pixel `offset_px` along the slice from the receiver, this side.
ivec2 slice_pixel(Slice slice, float offset_px) {
    return slice.pixel + ivec2(round(slice.direction * offset_px));
}

// The run of surface along one side of a slice: the last tap that hit a surface within r_far.
struct Run {
    vec3 previous_point;
    float previous_angle;
    float previous_offset;
    bool has_previous;
};

// A tap of one side of a slice, as `refine_crossing` fetches it again: its index j + 1 (0: none,
// or the receiver) and the pyramid level it was read from, in 6 bits. The tap loop carries
// these small references rather than the taps' texels, points and the run: on a SIMD
// rasteriser every variable assigned in the loop costs a masked store at every tap, whichever
// pixels take the branch, and carrying the gap's twelve values cost lavapipe about as many
// instructions as the search itself (callgrind, README "The GTAO pass on a SIMD rasteriser").
const uint TAP_REF_BITS = 6u;
const uint TAP_REF_MASK = (1u << TAP_REF_BITS) - 1u;

uint tap_ref(uint j, int level) {
    return (j + 1u) | (uint(level) << 3);
}

// Where a surface may leave r_far along one side of a slice, for `refine_crossing`: the last tap
// within r_far before it (0: the receiver), the run's last tap there (0: no run yet) and the
// tap beyond, a tap reference each (`gap_ref` k = 0, 1, 2). 0: no gap.
uint gap_of(uint inside_ref, uint run_ref, uint beyond_ref) {
    return inside_ref | (run_ref << TAP_REF_BITS) | (beyond_ref << (2u * TAP_REF_BITS));
}

uint gap_ref(uint gap, uint k) {
    return (gap >> (k * TAP_REF_BITS)) & TAP_REF_MASK;
}

// The depths of the front and back layers of an ND texel, as `occlude_tap` takes them.
vec2 layer_depths(uvec4 layers) {
    return vec2(nd_depth(layers.xy), nd_depth(layers.zw));
}

// What a tap found (for the search of the r_far crossing in `refine_crossing`).
const int TAP_INSIDE = 1;  // an occluder within r_far
const int TAP_PLANE = 2;   // a point within r_far on the receiver's tangent plane
const int TAP_BEYOND = 3;  // a surface point beyond r_far, or the background
const int TAP_BEYOND_PLANE = 4;  // a point beyond r_far on the receiver's tangent plane

// Marks in `occluded` the sectors that the surface at pixel q, `offset_px` along the slice,
// occludes, and extends the run. `depths`: its layers' linear depths, front and back (0: none).
// `narrow_width_px`: how far off the tap `narrow_on_screen` looks (0: no narrow test, a thin
// surface is taken at its measured thickness). `wide_bits` (narrow thickness): the sectors
// this tap occludes if it turns out not narrow on screen (0: it is no candidate; see
// `narrow_candidate`). `may_hide_solid`: whether a solid hidden behind
// this one, if the peeled layers hold one at q, could occlude sectors that this one does not
// (they are marked after all taps, by `hidden_solid_sectors`).
int occlude_tap(
    ivec2 q, vec2 depths, float offset_px, float narrow_width_px, Slice slice, inout Run run, inout uint occluded,
    out uint wide_bits, out bool may_hide_solid
) {
    // Straight-line code, every case computed and the result selected at the end, rather than
    // an early return per case: a SIMD rasteriser runs all cases for the group anyway, and an
    // early return costs it a masked store for every value assigned after it.
    float r_far2 = r_far_squared();
    float spacing_px = offset_px - run.previous_offset;
    float front_depth = depths.x;
    bool background = front_depth <= 0.0;
    vec3 ray = frame_pixel_ray(q);
    vec3 front = ray * front_depth - slice.p;
    float front_distance2 = dot(front, front);
    bool plane = on_tangent_plane(front, slice.n);
    bool beyond = front_distance2 > r_far2;
    // The tap's occluder is the stretch of its camera ray from the front point to
    // the back point, or (no back layer, or thickness none) on to infinity:
    // infinitely thick.
    float back_depth = depths.y;
    // Under narrow thickness only a *thin* object (thinner along the ray than half its
    // distance from p) is taken at its measured thickness, where it is also narrow on
    // screen; a thick one is taken as infinitely thick. Under layer thickness every tap with
    // a back layer is measured: consecutive taps on one surface join (below), so a run's
    // front-to-back stretches leave no gap between them, and a thick solid whose back the
    // second layer holds is bounded by it (the suite's combined AO, where layer thickness is
    // the default: blocks-closeup 0.028 → 0.022, hiv-protease 0.022 → 0.020; taking thick taps
    // as infinitely thick had been chosen before the joins).
    // Lengths along the ray are kept in view depth (a point is front + ray·s) and scaled by
    // |ray|², so that the tap needs one square root and no division of its own rather than a
    // normalised ray: on a SIMD rasteriser those are the slowest instructions of a tap.
    float ray_length2 = dot(ray, ray);
    float depth_span = back_depth - front_depth;
    bool has_back = depth_span > 0.0;
    // Its thickness along the ray, depth_span·|ray|, under half its distance from p (squared).
    bool thin = has_back && depth_span * depth_span * ray_length2 < 0.25 * front_distance2;
    // Under narrow thickness a thin tap within r_far is taken as narrow here (at its measured
    // thickness); whether it is (`narrow_on_screen`) is tested after the slice's taps, and
    // where it is not, `wide_bits` are marked too.
    bool narrow_candidate =
        THICKNESS == VKAO_GTAO_THICKNESS_NARROW && thin && !beyond && !background && !plane && narrow_width_px > 0.0;
    // Within r_far: the tap's stretch of camera ray from its front point to its back
    // point under layer thickness, or when thin under narrow thickness, else on to infinity.
    // Beyond r_far the front point is no occluder of the capped term, but the object
    // behind it can still reach into the r_far sphere (an overhang over a crevice,
    // molecules' atoms): there its measured stretch, front to back layer, counts for
    // the part inside the sphere. Infinite thickness is not assumed that far out: a
    // distant pole would cast its shadow over everything behind it.
    bool measured = beyond || (THICKNESS == VKAO_GTAO_THICKNESS_LAYERS && has_back)
        || (THICKNESS == VKAO_GTAO_THICKNESS_NARROW && thin);
    // Along the ray from the front point: where the occluding stretch starts and (when
    // measured) ends, in view depth past the front point; beyond r_far, clipped to the sphere
    // |front + ray·s| = r_far, a quadratic ray_length2·s² + 2·half_b·s + |front|² − r_far² = 0.
    // Its roots are (−half_b ± root) / ray_length2; every depth below is kept multiplied by
    // ray_length2 (> 0), which keeps the comparisons, and the points are taken as many times
    // as far from p, which keeps their angles.
    float half_b = dot(front, ray);
    float discriminant = half_b * half_b - ray_length2 * (front_distance2 - r_far2);
    float root = sqrt(max(discriminant, 0.0));
    float scaled_exit = -half_b + root;
    float scaled_span = depth_span * ray_length2;
    float scaled_near = beyond ? max(-half_b - root, 0.0) : 0.0;
    float scaled_far = beyond ? min(scaled_span, scaled_exit) : scaled_span;
    // Beyond r_far, no back layer or a stretch that misses the sphere occludes nothing.
    bool misses = beyond && (!has_back || discriminant <= 0.0 || scaled_near >= scaled_far);
    vec3 scaled_front = front * ray_length2;
    vec3 near_point = scaled_front + ray * scaled_near;
    vec3 far_point = scaled_front + ray * scaled_far;
    vec2 angles = slice_angles(slice, near_point, far_point);
    float front_angle = angles.x;
    float far_angle = angles.y;
    float end_angle = measured ? far_angle : (front_angle >= 0.0 ? PI : -PI);
    // The stretch heads away from the camera, toward ±π on the front point's side;
    // keep its end on that side where atan wraps.
    if (end_angle - front_angle < -PI) end_angle += 2.0 * PI;
    if (end_angle - front_angle > PI) end_angle -= 2.0 * PI;
    // A tap whose front point lies beyond r_far is no part of a surface continuous
    // with the receiver's neighbourhood: it neither joins nor starts a run.
    // Two consecutive taps on one continuous surface (closer in space than a few
    // times their screen spacing at that depth) occlude every direction between
    // them too: with measured thickness, the few taps of a slice would otherwise
    // leave gaps in a wall or a sheet. A jump (a pole, then the floor far behind it)
    // leaves the gap open: that is the free space behind a thin object.
    vec3 step = front - run.previous_point;
    float join = continuous_reach(spacing_px, front_depth) + 1e-6;
    bool joins = !beyond && run.has_previous && dot(step, step) < join * join;
    // The stretch and the join share the front point's angle, so together they are
    // one interval: one sector_bits for both.
    float joined_angle = joins ? run.previous_angle : front_angle;
    float lo = min(min(front_angle, end_angle), joined_angle);
    float hi = max(max(front_angle, end_angle), joined_angle);
    bool occludes = !background && !plane && !misses;
    occluded |= occludes ? sector_bits(lo - slice.start, hi - slice.start) : 0u;
    // The same stretch taken as infinitely thick (the front point's side's end at ±π), for a
    // narrow candidate.
    wide_bits = 0u;
    if (THICKNESS == VKAO_GTAO_THICKNESS_NARROW) {
        float wide_end = front_angle >= 0.0 ? PI : -PI;
        float wide_lo = min(min(front_angle, wide_end), joined_angle);
        float wide_hi = max(max(front_angle, wide_end), joined_angle);
        wide_bits = narrow_candidate ? sector_bits(wide_lo - slice.start, wide_hi - slice.start) : 0u;
    }
    // A solid hidden behind this one (an atom behind the front one) lies on the same ray
    // past the back face. It can add sectors only where the ray leaves the r_far sphere past
    // that face, and only behind a solid taken at its measured thickness or on the tangent
    // plane: behind one taken as infinitely thick every direction it covers is marked already.
    // Tested without the peeled layers, so that the tap loop need not read them.
    // (A ray that misses the sphere may pass: `hidden_solid_sectors` finds that it occludes
    // nothing.)
    may_hide_solid = PEEL && !background && has_back && (measured || plane) && scaled_exit > scaled_span;
    if (background) return TAP_BEYOND;
    if (plane) return beyond ? TAP_BEYOND_PLANE : TAP_PLANE;
    if (beyond) return TAP_BEYOND;
    run = Run(front, front_angle, offset_px, true);
    return TAP_INSIDE;
}

// The wall seen edge-on once more: on screen it is sampled at a few pixels, each a long step in
// depth (at 320x240, a 35 cm deep shelf wall spans 8 pixels), so the last pixel within r_far
// can lie well short of where the wall crosses the sphere. Where the pixel `inside` (within
// r_far, off the tangent plane) and the pixel `beyond` lie on one plane (the
// second within 6° of the first's tangent plane), the surface between them is taken as that
// plane: the directions from `inside`'s point to the sphere's crossing are occluded too.
// `a_angle`: the angle `occlude_tap` found for `inside`'s point (the run's last).
void occlude_to_crossing(
    ivec2 inside, uvec2 a_texel, float a_angle, ivec2 beyond, uvec2 b_texel, Slice slice, inout uint occluded
) {
    if (inside == slice.pixel || inside == beyond) return;
    float b_depth = nd_depth(b_texel);
    if (b_depth <= 0.0) return;
    vec3 a = offset_from(slice.p, inside, nd_depth(a_texel));
    vec3 b = offset_from(slice.p, beyond, b_depth);
    vec3 ab = b - a;
    float ab_length2 = dot(ab, ab);
    // b within 6° of a's tangent plane, |ab·n| ≤ 0.1·|ab|, squared and with a's normal as
    // decoded before normalisation (m = |m|·n): no square root.
    vec3 a_normal = nd_normal_direction(a_texel);
    float across = dot(ab, a_normal);
    if (ab_length2 <= 0.0 || on_tangent_plane(a, slice.n) || across * across > 0.01 * ab_length2 * dot(a_normal, a_normal)) return;
    // |a + t·ab| = r_far for t in (0, 1]: a is within, b beyond.
    float half_b = dot(a, ab);
    float c = dot(a, a) - r_far_squared();
    float discriminant = half_b * half_b - ab_length2 * c;
    if (discriminant < 0.0) return;
    // t·|ab|², and the crossing taken |ab|² times as far from p (the same angle): no division.
    float scaled_t = clamp(-half_b + sqrt(discriminant), 0.0, ab_length2);
    vec3 crossing = a * ab_length2 + ab * scaled_t;
    float crossing_angle = slice_angle(slice, crossing);
    occluded |= sector_bits(min(a_angle, crossing_angle) - slice.start, max(a_angle, crossing_angle) - slice.start);
}

// Bisection steps of `refine_crossing`: a gap of g pixels is narrowed to g/4. Chosen on the
// suite among 0, 1, 2, 3 and 4: 2, 3 and 4 give the same figures in every case (the point's
// angle is what counts, and the plane's crossing carries the rest), 1 leaves the shelves
// 0.002 brighter, 0 (the plane's crossing from the taps alone) loses most of the gain.
const int CROSSING_BISECTIONS = 2;

// Between a tap within r_far and the next one beyond it (the `gap`), a surface may reach into the r_far sphere unseen by either tap: a
// wall seen edge-on, whose few pixels on screen stand for a large part of the receiver's
// hemisphere (a cell of shelves seen from the front, a room's side walls). Bisects the gap for
// the last surface point within r_far and takes it as a tap of its own. Where nothing is there
// (a pole in front of the floor: every point between is the floor or the pole beyond), the
// bisection finds only the tangent plane, which occludes nothing.
// The gap's taps are fetched again (see `tap_ref`).
// A tap of a slice's side again, from its reference (not 0): its offset, pixel and front layer,
// read from the pyramid level the tap loop read it from.
struct TapAgain {
    float offset;
    ivec2 pixel;
    uvec2 front;
};

TapAgain fetch_tap(uint ref, Slice slice) {
    float offset = tap_offsets[(ref & 7u) - 1u];
    ivec2 q = slice_pixel(slice, offset);
    return TapAgain(offset, q, fetch_nd_level(q, int(ref >> 3)).xy);
}

// The bisection of a gap along the slice, offsets lo (within r_far) to hi (beyond), as
// `refine_crossing` narrows it.
struct Bisection {
    float lo;
    float hi;
    ivec2 lo_pixel;
    ivec2 hi_pixel;
    uvec2 inside;       // front layer at lo_pixel
    uvec2 beyond;       // front layer at hi_pixel
    bool found;         // a surface point within r_far found between the taps
    uvec4 found_layers; // its texel
};

// One bisection step: the gap's midpoint replaces lo if it holds a surface point within r_far,
// else hi.
void bisect_gap(Slice slice, float r_far2, inout Bisection search) {
    float mid = 0.5 * (search.lo + search.hi);
    ivec2 q = slice_pixel(slice, mid);
    uvec4 layers = texelFetch(nd_layers, q, 0);
    float depth = nd_depth(layers.xy);
    vec3 point = offset_from(slice.p, q, depth);
    if (depth > 0.0 && dot(point, point) <= r_far2) {
        search.lo = mid;
        if (q != slice.pixel) {
            search.found = true;
            search.lo_pixel = q;
            search.found_layers = layers;
            search.inside = layers.xy;
        }
    } else {
        search.hi = mid;
        search.hi_pixel = q;
        search.beyond = layers.xy;
    }
}

void refine_crossing(uint gap, Slice slice, uvec2 receiver, inout uint occluded) {
    float r_far2 = r_far_squared();
    uint inside_ref = gap_ref(gap, 0u);
    uint run_ref = gap_ref(gap, 1u);
    // The receiver, when no tap within r_far came before the gap.
    TapAgain inside_tap = inside_ref == 0u ? TapAgain(0.0, slice.pixel, receiver) : fetch_tap(inside_ref, slice);
    TapAgain beyond_tap = fetch_tap(gap_ref(gap, 2u), slice);
    float gap_lo = inside_tap.offset;
    float gap_hi = beyond_tap.offset;
    // The run as it stood at the gap: its last tap's front point, as `occlude_tap` took it.
    Run run = Run(vec3(0.0), 0.0, 0.0, false);
    if (run_ref != 0u) {
        TapAgain last = fetch_tap(run_ref, slice);
        vec3 front = offset_from(slice.p, last.pixel, nd_depth(last.front));
        run = Run(front, slice_angle(slice, front), last.offset, true);
    }
    Bisection search =
        Bisection(gap_lo, gap_hi, inside_tap.pixel, beyond_tap.pixel, inside_tap.front, beyond_tap.front, false, uvec4(0u));
    // A loop of constant length, which the compiler unrolls, each step taken where the gap is
    // still wider than a pixel: a loop that ended there differed between pixels and cost
    // lavapipe its bookkeeping at every step, in every group of pixels, since the search runs
    // masked in all of them (README "Where the crossing search's share goes"). A step skipped
    // leaves the gap as it was, so the later ones are skipped too: the same as that loop's end.
    for (int i = 0; i < CROSSING_BISECTIONS; ++i) {
        if (search.hi - search.lo > 1.0) bisect_gap(slice, r_far2, search);
    }
    // Under narrow thickness the point found is taken at its measured thickness when thin (as
    // under layer thickness), without the narrow test.
    // The peeled solid behind the point found is left out: the tap loop's peel takes the taps'.
    uint wide_bits;  // none: no narrow test here
    bool may_hide_solid;
    if (search.found) {
        occlude_tap(
            search.lo_pixel, layer_depths(search.found_layers), search.lo, 0.0, slice, run, occluded, wide_bits, may_hide_solid
        );
    }
    // Past the tangent-plane test there, `inside` is the run's last point: the one found, or
    // the tap before (TAP_INSIDE; the receiver and its plane occlude nothing).
    occlude_to_crossing(search.lo_pixel, search.inside, run.previous_angle, search.hi_pixel, search.beyond, slice, occluded);
}

// The sectors that the peeled solid at tap pixel q occludes, if the peeled layers hold one there:
// its stretch of q's camera ray, front to back face, clipped to the r_far sphere. Read and
// marked in a loop after all taps, over the taps where `occlude_tap` found that one could
// count, rather than in the tap loop: there a SIMD rasteriser ran the fetch, these two
// arctangents and sector_bits at every tap for its group of pixels, whether or not a pixel's
// tap had a hidden solid in reach (see the loops in `main`).
uint hidden_solid_sectors(ivec2 q, Slice slice) {
    vec2 peel = texelFetch(nd_peel, q, 0).xy;
    // The points ray·d at view depth d within r_far of p: |ray·d − p|² ≤ r_far², a quadratic
    // in d, ray_length2·d² − 2·half_b·d + |p|² − r_far² ≤ 0.
    vec3 ray = frame_pixel_ray(q);
    float ray_length2 = dot(ray, ray);
    float half_b = dot(ray, slice.p);
    float discriminant = half_b * half_b - ray_length2 * (dot(slice.p, slice.p) - r_far_squared());
    float root = sqrt(max(discriminant, 0.0));
    // Its roots are (half_b ± root) / ray_length2: the depths are kept multiplied by
    // ray_length2 (> 0), and the points taken as many times as far from p (the same angles),
    // so that no division is needed (as in `occlude_tap`).
    float scaled_near = max(peel.x * ray_length2, half_b - root);
    float scaled_far = min(peel.y * ray_length2, half_b + root);
    if (peel.x <= 0.0 || discriminant <= 0.0 || scaled_near >= scaled_far) return 0u;
    vec3 scaled_p = slice.p * ray_length2;
    vec3 near_point = ray * scaled_near - scaled_p;
    vec3 far_point = ray * scaled_far - scaled_p;
    vec2 angles = slice_angles(slice, near_point, far_point);
    float near_angle = angles.x;
    float far_angle = angles.y;
    // The stretch heads away from the camera: keep its end on the near end's side where atan
    // wraps.
    if (far_angle - near_angle < -PI) far_angle += 2.0 * PI;
    if (far_angle - near_angle > PI) far_angle -= 2.0 * PI;
    return sector_bits(min(near_angle, far_angle) - slice.start, max(near_angle, far_angle) - slice.start);
}

// A slice's plane through the receiver, spanned by v and the screen direction `dir2`, and the
// valid half-circle of directions in it. weight: the length of the normal projected into the
// plane (the slice's share of the cosine lobe); 0 when the normal is nearly perpendicular to it.
struct SliceFrame {
    vec3 ortho;      // the screen direction made orthogonal to v (view space)
    float start;     // the half-circle's start: the projected normal's angle from v, − π/2
    float normal_x;  // cos and sin of that angle
    float normal_y;
    float weight;
};

SliceFrame slice_frame(vec2 dir2, vec3 n, vec3 v) {
    // View space: screen y points down, view y up.
    vec3 direction = vec3(dir2.x, -dir2.y, 0.0);
    vec3 ortho = normalize(direction - dot(direction, v) * v);
    vec3 axis = cross(ortho, v);
    vec3 projected = n - axis * dot(n, axis);
    float projected_length = length(projected);
    if (projected_length < 1e-4) return SliceFrame(ortho, 0.0, 1.0, 0.0, 0.0);
    // Angle of the projected normal from v, positive toward `ortho`.
    float inv_projected_length = 1.0 / projected_length;
    float normal_x = dot(projected, v) * inv_projected_length;
    float normal_y = dot(projected, ortho) * inv_projected_length;
    float normal_angle = fast_atan2(normal_y, normal_x);
    // Valid directions: the normal's half-circle [normal_angle − π/2, normal_angle + π/2].
    return SliceFrame(ortho, normal_angle - 0.5 * PI, normal_x, normal_y, projected_length);
}

// A gap as the pixel keeps it until the search: bits 0-17 as `gap_of` packs them, bit 18 the
// side it lies on (set: the slice's direction; clear: the opposite one), bits 19-23 its slice.
const uint GAP_BITS = (1u << (3u * TAP_REF_BITS)) - 1u;
const uint GAP_ON_POSITIVE_SIDE = 1u << (3u * TAP_REF_BITS);
const uint GAP_SLICE_SHIFT = 3u * TAP_REF_BITS + 1u;

// Slices of a receiver whose r_far disc is `disc_px` pixels in radius (before the frame's cap):
// the budget's `slices` where the denoise filters at its full width, and below that width
// slices · (full_filter_disc_px / disc_px)², rounded, up to `max_slices`. The denoise's width
// follows the disc, so its footprint, the pixels whose independent noise it averages, shrinks
// with the disc's area; the pass makes up for the loss with slices of its own. A molecule's
// atoms, a few pixels wide, are where this matters most: the denoise's plane and normal
// weights keep each atom apart, and three slices' noise was the larger part of the error
// (README "More slices where the denoise is narrow"). Mirrors `gtao_pixel_slices` in
// src/passes/gtao.rs.
uint pixel_slices(float disc_px) {
    float wanted = float(params.slices) * (params.full_filter_disc_px * params.full_filter_disc_px) / max(disc_px * disc_px, 1.0);
    return clamp(uint(wanted + 0.5), params.slices, max(params.max_slices, params.slices));
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    uvec2 receiver = texelFetch(nd_layers, pixel, 0).xy;
    float depth = nd_depth(receiver);
    if (depth <= 0.0) {
        out_accessibility = 1.0;
        return;
    }
    vec3 p = frame_pixel_ray(pixel) * depth;
    vec3 n = nd_normal(receiver);
    vec3 v = normalize(-p);
    // r_far's projection at the receiver: it sets the pixel's slices (as it sets the denoise's
    // width), and, capped at the frame, where the taps go.
    float disc_px = params.r_far * params.pixel_focal / depth;
    float radius_px = frame_disc_radius_px(disc_px, pixel);
    ivec2 size = ivec2(frame.viewport.xy);
    vec2 noise_pixel = vec2(pixel) + vec2(params.noise_shift_x, params.noise_shift_y);
    float rotation = gradient_noise(noise_pixel) * PI;
    float jitter = gradient_noise(noise_pixel + vec2(31.0, 79.0));
    // Every slice and side takes its taps at the same offsets: computed once per pixel.
    // The loops run to the push constant `steps` rather than to VKAO_GTAO_STEPS itself: a
    // bound known at compile time gets the tap loop unrolled, which made the pass 1.3x slower
    // on lavapipe (with or without [[dont_unroll]]).
    TapSpacing spacing = TapSpacing(jitter, radius_px);
    for (uint j = 0u; j < params.steps; ++j) tap_offsets[j] = tap_offset(spacing, j);
    // Slice s looks along rotation + π·s/slices: the first direction turned by a fixed step
    // (one cos/sin pair per pixel rather than per slice).
    vec2 slice_directions[VKAO_GTAO_MAX_SLICES];
    uint slice_sectors[VKAO_GTAO_MAX_SLICES];  // each slice's occluded sectors
    // The gaps of all slices and sides, searched after all taps (below).
    uint gaps[2 * VKAO_GTAO_MAX_SLICES];
    uint gap_count = 0u;
    vec2 next_direction = vec2(cos(rotation), sin(rotation));
    uint slices = pixel_slices(disc_px);
    vec2 turn = vec2(cos(PI / float(slices)), sin(PI / float(slices)));
    for (uint s = 0u; s < slices; ++s) {
        vec2 dir2 = next_direction;
        next_direction = vec2(dir2.x * turn.x - dir2.y * turn.y, dir2.x * turn.y + dir2.y * turn.x);
        slice_directions[s] = dir2;
        slice_sectors[s] = 0u;
        SliceFrame slice_plane = slice_frame(dir2, n, v);
        if (slice_plane.weight == 0.0) continue;
        uint occluded = 0u;
        // The taps that may have a peeled solid in reach, numbered by `tap_bit` (marked after
        // both sides' taps).
        uint hidden_taps = 0u;
        // The narrow candidates among the taps (`occlude_tap`), numbered as hidden_taps, with
        // what their test needs: the sectors they occlude if not narrow, their front depths and
        // how far off them to look.
        uint narrow_taps = 0u;
        uint narrow_wide_bits[2 * VKAO_GTAO_STEPS];
        float narrow_depths[2 * VKAO_GTAO_STEPS];
        float narrow_widths[2 * VKAO_GTAO_STEPS];
        Slice slice = Slice(pixel, p, n, v, slice_plane.ortho, slice_plane.start, dir2);
        for (int side = -1; side <= 1; side += 2) {
            slice.direction = dir2 * float(side);
            Run run = Run(vec3(0.0), 0.0, 0.0, false);
            // For refine_crossing: the last tap within r_far (the receiver to begin with), the
            // run's last tap, and the first place on this side where a surface may leave r_far,
            // searched after all taps rather than inside the tap loop, where (pixels leaving at
            // different taps) the search's code would run at every tap for the group.
            uint inside_ref = 0u;
            uint run_ref = 0u;
            uint gap = 0u;
            int last_found = TAP_PLANE;  // the receiver: within r_far, no occluder
            for (uint j = 0u; j < params.steps; ++j) {
                float offset_px = tap_offsets[j];
                ivec2 q = slice_pixel(slice, offset_px);
                if (any(lessThan(q, ivec2(0))) || any(greaterThanEqual(q, size)) || q == pixel) continue;
                // A tap stands for the stretch of slice up to the previous one.
                float spacing_px = offset_px - run.previous_offset;
                // Narrow thickness: the neighbours are half a tap spacing away (at least 3
                // pixels, so a pole a few pixels wide is crossed). Chosen on the suite's tuning
                // cases among max(1|2|3, 0.5·spacing) and max(2, spacing).
                float narrow_width = max(3.0, 0.5 * spacing_px);
                int level = nd_level_for_area(spacing_px * spacing_px, params.use_mips);
                vec2 depths = layer_depths(fetch_nd_level(q, level));
                uint wide_bits;
                bool may_hide_solid;
                int found = occlude_tap(q, depths, offset_px, narrow_width, slice, run, occluded, wide_bits, may_hide_solid);
                uint bit = tap_bit(side, j);
                if (THICKNESS == VKAO_GTAO_THICKNESS_NARROW && wide_bits != 0u) {
                    narrow_taps |= 1u << bit;
                    narrow_wide_bits[bit] = wide_bits;
                    narrow_depths[bit] = depths.x;
                    narrow_widths[bit] = narrow_width;
                }
                // A tap read from a coarser level of the pyramid is a blend of pixels that need
                // not lie in front of q's peeled solid: `occlude_tap`'s test holds for level 0.
                may_hide_solid = may_hide_solid || (PEEL && level > 0 && depths.x > 0.0);
                if (may_hide_solid) hidden_taps |= 1u << bit;
                uint ref = tap_ref(j, level);
                // Where a surface may leave r_far between two taps: after a tap within r_far,
                // a tap beyond it (not the receiver's plane going on past r_far, the common
                // case, which hides nothing), or the receiver's plane again after an
                // occluder (a wall, then the next cell's back panel seen past it).
                bool plane = found == TAP_PLANE || found == TAP_BEYOND_PLANE;
                bool last_inside = last_found == TAP_INSIDE || last_found == TAP_PLANE;
                bool leaves = (found == TAP_BEYOND && last_inside) || (plane && last_found == TAP_INSIDE);
                if (CROSSING && leaves && gap == 0u) gap = gap_of(inside_ref, run_ref, ref);
                last_found = found;
                if (found == TAP_INSIDE || found == TAP_PLANE) inside_ref = ref;
                if (found == TAP_INSIDE) run_ref = ref;
            }
            if (CROSSING && gap != 0u) {
                gaps[gap_count] = gap | (side > 0 ? GAP_ON_POSITIVE_SIDE : 0u) | (s << GAP_SLICE_SHIFT);
                gap_count += 1u;
            }
        }
        // The narrow test, in a loop over the candidates: in the tap loop a SIMD rasteriser ran
        // its four fetches at every tap for its group of pixels, candidate or not.
        while (THICKNESS == VKAO_GTAO_THICKNESS_NARROW && narrow_taps != 0u) {
            uint bit = uint(findLSB(narrow_taps));
            narrow_taps &= narrow_taps - 1u;
            ivec2 q = tap_bit_pixel(bit, pixel, dir2);
            vec2 direction = bit >= params.steps ? dir2 : -dir2;
            float front_depth = narrow_depths[bit];
            vec3 front = offset_from(p, q, front_depth);
            if (!narrow_on_screen(q, front, p, front_depth, direction, narrow_widths[bit])) occluded |= narrow_wide_bits[bit];
        }
        // The peeled solids' sectors, in a loop over the taps that may have one in reach.
        while (PEEL && hidden_taps != 0u) {
            uint bit = uint(findLSB(hidden_taps));
            hidden_taps &= hidden_taps - 1u;
            occluded |= hidden_solid_sectors(tap_bit_pixel(bit, pixel, dir2), slice);
        }
        slice_sectors[s] = occluded;
    }
    // The search runs in a loop of its own over the pixel's gaps, after all slices' taps: a
    // SIMD rasteriser runs the body of an `if` for its whole group of pixels whether or not a
    // pixel takes it, but a loop only as many times as the group's busiest pixel needs (once
    // at least). Searched after each side's taps, it ran once per side.
    for (uint g = 0u; g < gap_count; ++g) {
        uint gap = gaps[g];
        uint s = gap >> GAP_SLICE_SHIFT;
        vec2 dir2 = slice_directions[s];
        SliceFrame slice_plane = slice_frame(dir2, n, v);
        vec2 direction = (gap & GAP_ON_POSITIVE_SIDE) != 0u ? dir2 : -dir2;
        Slice slice = Slice(pixel, p, n, v, slice_plane.ortho, slice_plane.start, direction);
        uint occluded = slice_sectors[s];
        refine_crossing(gap & GAP_BITS, slice, receiver, occluded);
        slice_sectors[s] = occluded;
    }
    float visible = 0.0;
    float total = 0.0;
    for (uint s = 0u; s < slices; ++s) {
        SliceFrame slice_plane = slice_frame(slice_directions[s], n, v);
        if (slice_plane.weight == 0.0) continue;
        float start = slice_plane.start;
        float normal_x = slice_plane.normal_x;
        float normal_y = slice_plane.normal_y;
        float projected_length = slice_plane.weight;
        // Integrate the cosine lobe, weighted by |sin θ| (the slice's Jacobian), over the valid
        // half-circle, and subtract the occluded sectors' share: runs of set bits, each one
        // closed-form integral (no per-sector loop).
        float slice_total = half_circle_integral(start + 0.5 * PI, normal_x, normal_y);
        // A bound at start + φ: sin = sin(start)·cos φ + cos(start)·sin φ, and sin(start) =
        // −cos n, cos(start) = sin n.
        mat2 from_start = mat2(-normal_x, normal_y, normal_y, normal_x);
        float slice_occluded = 0.0;
        uint bits = slice_sectors[s];
        while (bits != 0u) {
            int first = findLSB(bits);
            uint shifted = bits >> uint(first);
            // Length of the run of ones starting at `first`.
            int run = shifted == 0xFFFFFFFFu ? 32 - first : findLSB(~shifted);
            float a = start + PI * float(first) / float(SECTORS);
            float b = start + PI * float(first + run) / float(SECTORS);
            vec2 sin_cos_a = from_start * SECTOR_BOUND_COS_SIN[first];
            vec2 sin_cos_b = from_start * SECTOR_BOUND_COS_SIN[first + run];
            slice_occluded += arc_integral(a, sin_cos_a, b, sin_cos_b, normal_x, normal_y);
            bits &= run + first >= 32 ? 0u : (0xFFFFFFFFu << uint(first + run));
        }
        float slice_visible = max(slice_total - slice_occluded, 0.0);
        visible += projected_length * slice_visible;
        total += projected_length * slice_total;
    }
    out_accessibility = total > 0.0 ? clamp(visible / total, 0.0, 1.0) : 1.0;
}

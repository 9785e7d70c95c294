// SSILVB/Bitmask.fxh: the visibility bitmask of one slice (Therrien, Levesque, Gilet 2023), the visibility
// representation of SSILVB. SSILVB/Horizons.fxh implements the same interface with two horizon angles (the
// GTAO and HBIL baselines); SSILVB/Slices.fxh marches the samples and calls it.
//
// 32 sectors split the half circle of the slice around the projected normal, [n - pi/2, n + pi/2]. A depth
// sample occludes the sectors between its front face and its back face (the front pushed back by a
// thickness); AO is the unset fraction; a sample lights only the sectors it newly occludes.
//
// Sectors have equal cosine-weighted measure: the slice's share of the projected hemisphere at angle t is
// cos(t - n) |sin t| (GTAO's slice integrand), whose integral over the half circle is M = cos n + n sin n;
// sector coordinates are its normalised integral (the slice CDF, as in M. Salm's GT-VBAO). Unset bits / 32 is
// then the cosine-weighted visibility, and a fully lit slice of radiance L gives exactly L: no separate N.w
// term, no 2/pi hidden in an intensity constant. (Sectors uniform in angle with an explicit cosine, the
// paper's choice, gave a mean AO error of 0.0346 against 0.0298 at commit 2c84ce5, and were retired.)
#ifndef _SSILVB_BITMASK_FXH
#define _SSILVB_BITMASK_FXH

#include "Settings.fxh"
#include "Host.fxh"
#include "Sampling.fxh"
#include "Thickness.fxh"

// Light beyond the AO radius has a mask of its own (_SSILVB_FAR_HORIZON), where there is indirect light.
#define _SSILVB_LIGHT_MASK (_SSILVB_FAR_HORIZON && SSILVB_FEATURES >= 2)

// A depth further than any sample's: the previous sample of a side's first sample, and of a sample after one
// outside the search sphere. Nothing connects to it.
static const float SSILVB_NO_SAMPLE_Z = 1e30;

struct SSILVB_Visibility
{
    uint mask;   // occluded within the indirect radius: what directional ambient sees (and indirect light, but
                 // for _SSILVB_FAR_HORIZON)
    uint aoMask; // occluded within the AO radius (a subset of mask)
#if _SSILVB_LIGHT_MASK
    uint litMask; // lit: mask, but beyond the AO radius each sample's horizon (_SSILVB_FAR_HORIZON)
#endif
    // The side being marched: its sector coordinates' factors (SSILVB_SectorCoord, SSILVB_SectorCoordView).
    float sideA; // a of SSILVB_SectorCoordView
    float sideB; // b of both
    // Connected samples: the previous sample on this side, its sector coordinate, depth and screen distance
    // from the pixel, the distance pre-multiplied as SSILVB_VisibilityAdd compares it. No sample to connect to
    // is a depth no sample reaches (SSILVB_NO_SAMPLE_Z), so the connection test needs no flag of its own.
    float prevU;
    float prevZ;
    float prevDist;
#if _SSILVB_RADIUS_CLIP
    bool prevAbove; // whether it occluded (above the tangent plane; at 2, and inside the sphere)
#endif
#if _SSILVB_RADIUS_CLIP == 1
    float prevD2; // its squared distance from the pixel
#endif
};

// The slice CDF. A direction at angle t from the view vector (t > 0 towards ortho) has the cosine-weighted
// measure of [n - pi/2, t] over M; GTAO's arc integral from the view vector to t, 0.25 (cos n - cos(2t - n)) +
// 0.5 t sin n, gives it with below (the part on the -ortho side) as below / M + side arc / M, the side being
// the sign of t: a side's directions lie on its own side of the view vector, so the side picks the piece.
// Samples read at texel centres can stray across t = 0 by a few degrees; there the two pieces differ by
// t^2 cos n / M, under 0.02 of a sector. Two expansions of cos(2t - n) give it with no angle; a sample's front
// face takes the first, its back face the second.

// The coordinate of side `side`'s edge: 1 on side +1, 0 on side -1. A select on the side, which is uniform, where
// 0.5 + 0.5 side took a VALU instruction per sample.
float SSILVB_SideEdge(float side)
{
    return side > 0.0 ? 1.0 : 0.0;
}

// h(c) = acos(c) + c sqrt(1 - c^2) for c in [0, 1] (SSILVB_SectorCoord) is sqrt(1 - c) times this cubic, fitted
// to it (least squares, reweighted towards the largest errors): |error| < 1.3e-4, which moves a sector coordinate
// by at most 6e-5, 0.002 of a sector. At c = 0 it is h(0) itself.
float SSILVB_AngleTermCubic(float c)
{
    return ((-0.08538528 * c + 0.55121409) * c + 0.79087413) * c + 1.57067376;
}

// Sector coordinate in [0, 1] (0 at the -ortho edge of the half circle, 1 at the +ortho edge) of a direction
// by its elevation cosine c = cos(t - n) in [0, 1], on the side the visibility was begun on. With a = t - n,
// cos 2a = 2c^2 - 1 and sin 2a = sign(a) 2c sqrt(1 - c^2) expand the arc into
//     0.5 (cos n (1 - c^2) + n sin n + sign(a) sin n h(c)),
// so the coordinate is e + b c^2 + kSin (sign(a) side h(c) - h(0)): e the side's edge (1 on side +1, 0 on
// side -1), b = -side kCos. The elevation is exact where it matters most: a sample in the tangent plane, off
// the slice plane as texel centres are, is at the edge (c = 0), as it must be for open planes to stay open.
// sign(a) side is -1 between the view vector and the projected normal, where the normal leans to the side:
// there both c and dot(w, V) exceed cos n (`cosV`), and nowhere else in the slice plane. (Commit cfe8d6d took
// +1 everywhere, which mapped those directions to their mirror image across the normal's coordinate, up to
// 0.45 too far along: AO MAE 0.0258 against 0.0242 now over the 26 test-size captures at Medium.)
float SSILVB_SectorCoord(SSILVB_Visibility v, SSILVB_Slice s, float c, float cosV, float side)
{
    // The sign on the square root's factor, not on h, so that the product and h(0) fold into one fma (a VALU
    // instruction fewer per sample; the one rounding is the more exact)
    float root = sqrt(1.0 - c);
    root = min(c, cosV) > s.cosN ? -root : root;
    // e from the side, which is uniform (no register), and h(0) a constant
    return saturate(SSILVB_SideEdge(side) + v.sideB * (c * c) +
                    s.kSin * (SSILVB_AngleTermCubic(c) * root - SSILVB_AngleTermCubic(0.0)));
}

// O(x) = asin(x) + x sqrt(1 - x^2) for x in [-1, 1] (SSILVB_SectorCoordView): odd and C1 (O' = 2 sqrt(1 - x^2)),
// so an odd polynomial fits it with no square root, fitted by reweighted least squares (equiripple). Where light
// is gathered, x times a quadratic in x^2, |error| < 2.8e-3, which moves a back face's sector coordinate by at most
// 8.4e-4, 0.027 of a sector (a cubic, 1.1e-3, cost a VALU instruction more per sample for AO errors within 0.13 %
// on the 26 test-size captures at Medium, indirect light's within 0.4 %). Without light, x (a + b x^2), |error| <
// 1.05e-2, a tenth of a sector, a VALU instruction fewer: AO within 0.3 % of the quadratic's on the 26 captures of
// either size at Medium, but with light pole's faint indirect bias moved by 2.4 % at 960 x 540 (0.170 -> 0.174).
// (The same quadratic for h, front faces, moved indirect light by up to 4 %: their coordinate is the exact one.)
float SSILVB_ViewAngleTerm(float x)
{
    float x2 = x * x;
#if SSILVB_FEATURES >= 2
    return x * ((-0.17207453 * x2 - 0.23811157) * x2 + 1.98370658);
#else
    return x * (-0.46376084 * x2 + 2.04497971);
#endif
}

// The same coordinate by x = cos t = dot(w, V): cos 2t = 2x^2 - 1 and sin 2t = side 2x sqrt(1 - x^2) expand the
// arc into side (0.5 cos n (1 - x^2) + 0.5 sin n (pi / 2 - O(x))), so the coordinate is a + b x^2 - kSin O(x)
// with the same b and an a of its own (SSILVB_VisibilityBegin): no square root and no sign. Measured from V, a
// direction off the slice plane is lifted off the edge by its angle out of the plane, so this is for back
// faces, which are put at the edge where they lie below the tangent plane (SSILVB_VisibilityAdd); front
// faces this way too darkened open planes (tried, not kept).
float SSILVB_SectorCoordView(SSILVB_Visibility v, SSILVB_Slice s, float x)
{
    return saturate(v.sideA + v.sideB * (x * x) - s.kSin * SSILVB_ViewAngleTerm(x));
}

// The share of a sector that an occluded range must cover to take it (SSILVB_SectorMask), by the steps per side
// within the AO radius. The margin below a half makes up for the parts of occluders that fall between samples,
// and takes sectors they do not cover where none falls between them: its best value grows with the steps. A
// twentieth up to Ultra's 12 steps (measured best there), rising linearly to a half, the talk's rounding, at 32
// (the bench's `dense`, measured best there; a twentieth made AO darker at 32 steps than at 12 around thin
// objects; README, "Sector rounding"). A table, read with a uniform index: a scalar load, where the arithmetic on
// the step count would hold two vector registers through the march (or cost an instruction per sample for
// 1 - cover). _SSILVB_SECTOR_COVER, where defined, is the share at every step count instead.
static const float2 SSILVB_COVER_BY_STEPS[21] = { // 12 steps (and fewer) to 32 (and more): cover, 1 - cover
    float2(0.05, 0.95), float2(0.0725, 0.9275), float2(0.095, 0.905), float2(0.1175, 0.8825),
    float2(0.14, 0.86), float2(0.1625, 0.8375), float2(0.185, 0.815), float2(0.2075, 0.7925),
    float2(0.23, 0.77), float2(0.2525, 0.7475), float2(0.275, 0.725), float2(0.2975, 0.7025),
    float2(0.32, 0.68), float2(0.3425, 0.6575), float2(0.365, 0.635), float2(0.3875, 0.6125),
    float2(0.41, 0.59), float2(0.4325, 0.5675), float2(0.455, 0.545), float2(0.4775, 0.5225),
    float2(0.5, 0.5) };

float2 SSILVB_SectorCover(int steps)
{
#ifdef _SSILVB_SECTOR_COVER
    return float2(_SSILVB_SECTOR_COVER, 1.0 - _SSILVB_SECTOR_COVER);
#else
    return SSILVB_COVER_BY_STEPS[clamp(steps - 12, 0, 20)];
#endif
}

// Bits of the sectors that [u0, u1] covers by at least cover.x of each (cover.y = 1 - cover.x): the first sector
// is the one 32 u0 + cover.x falls in, the last the one before 32 u1 + cover.y (cover 0.5 rounds both ends).
// Start and count follow Blender's correction of the paper's Algorithm 1 (eevee_horizon_scan_lib.glsl). (Floor,
// "covers all", gave 0.0351 against round's 0.0298 at commit 2c84ce5.)
uint SSILVB_SectorMask(float u0, float u1, float2 cover)
{
    // u0 <= u1 in [0, 1] and cover.x in (0, 0.5], so 0 <= a <= b <= 32, and truncation rounds with no float
    // instruction
    uint a = uint(u0 * 32.0 + cover.x), b = uint(u1 * 32.0 + cover.y);
    // count in [0, 32]: (1 << count) - 1 below 32 (no bits at 0), the full mask at 32 by the select (a shift by 32
    // is undefined in HLSL and GLSL, and its value is discarded). a = 32 comes only with count 0, whose 0 shifted
    // is 0 on every host (D3D and Mesa take the shift modulo 32, NVIDIA's PTX clamps it). A VALU instruction fewer
    // per sample than testing b <= a first. The select stays where far samples light down to the edge (the mask
    // of lit sectors): there a count taken as at most 31 left the last sector of a range over the whole half circle
    // open to occlusion and lit, and indirect light exceeded what the occlusion lets through, by up to 0.009 in
    // tests/shaders/test_lighting.py's normalisation test (commit 46aaa01, reverted).
    uint count = b - a;
#if _SSILVB_LIGHT_MASK
    return count >= 32u ? 0xFFFFFFFFu : ((1u << count) - 1u) << a;
#else
    // Where the lit sectors are the occluded ones (no mask of lit sectors), the count taken as at most 31 needs no
    // select: a range over the whole half circle, which one side's samples span only at a grazing pixel, leaves its
    // last sector open for occlusion and light alike (2 VALU fewer per sample on RDNA2; AO MAE within 0.06 % on the
    // 26 test-size captures at Medium).
    return ((1u << min(count, 31u)) - 1u) << a;
#endif
}

// ---- The representation's interface (the same in SSILVB/Horizons.fxh) -----------------------------------------

// Light arrives through this representation (the march fetches normals and colour for it).
#define SSILVB_VISIBILITY_LIGHTS 1

// The sides' factors of the sector coordinates (SSILVB_SectorCoord, SSILVB_SectorCoordView): b = -side kCos, and
// SSILVB_SectorCoordView's a puts the +ortho edge (x = -sin n) at 1 on side +1, the -ortho edge (x = sin n) at 0
// on side -1: a = 1 + kCos sin^2 n - kSin O(sin n) and 1 minus that (the fitted O's own value, which keeps both
// edges exact). The slice begins with side +1's.
SSILVB_Visibility SSILVB_VisibilityBegin(SSILVB_Slice s)
{
    SSILVB_Visibility v;
    v.mask = 0u;
    v.aoMask = 0u;
#if _SSILVB_LIGHT_MASK
    v.litMask = 0u;
#endif
    v.sideA = 1.0 + s.kCos * (s.sinN * s.sinN) - s.kSin * SSILVB_ViewAngleTerm(s.sinN);
    v.sideB = -s.kCos;
    v.prevU = 0.0; v.prevZ = SSILVB_NO_SAMPLE_Z; v.prevDist = 0.0;
#if _SSILVB_RADIUS_CLIP
    v.prevAbove = false;
#endif
#if _SSILVB_RADIUS_CLIP == 1
    v.prevD2 = 0.0;
#endif
    return v;
}

// Side `side` of slice s: +1 (towards ortho) first, then -1 (SSILVB_MarchSlice's order), whose factors follow
// from the first side's with nothing else held through the march (each side's from the slice's CDF terms
// cost 3 registers more, and a wave per SIMD on RDNA2).
void SSILVB_VisibilityBeginSide(inout SSILVB_Visibility v, SSILVB_Slice s, float side)
{
    // side is uniform: +1 keeps the factors, -1 mirrors them (a to 1 - a, b to -b), by arithmetic on it rather
    // than a select per factor (2 VALU per side where 4 were)
    v.sideA = side * v.sideA + (side > 0.0 ? 0.0 : 1.0);
    v.sideB *= side;
    v.prevU = 0.0; v.prevZ = SSILVB_NO_SAMPLE_Z; v.prevDist = 0.0;
}

// A sample that occludes nothing: below the pixel's tangent plane (its back face lower still), or outside the
// search sphere. The next sample may connect to the first kind, at the horizon (SSILVB_VisibilityNext).
void SSILVB_VisibilityBelow(inout SSILVB_Visibility v, SSILVB_Sample smp)
{
    v.prevU = SSILVB_SideEdge(smp.side);
#if _SSILVB_RADIUS_CLIP
    v.prevAbove = false;
#endif
}

// After every sample (SSILVB_Gather): the next sample on this side may connect to it, unless it lay outside the
// search sphere (`inside` false).
void SSILVB_VisibilityNext(inout SSILVB_Visibility v, SSILVB_Sample smp, SSILVB_Params prm, bool inside)
{
    v.prevZ = inside ? smp.position.z : SSILVB_NO_SAMPLE_Z;
    v.prevDist = smp.dist * prm.continuityPx;
#if _SSILVB_RADIUS_CLIP == 1
    v.prevD2 = smp.d2;
#endif
}

// How thick a sample is taken to be (the back face's depth behind its front face).
float SSILVB_SampleThickness(SSILVB_Sample smp, SSILVB_Params prm)
{
#if _SSILVB_THICKNESS_MODEL == 0
    return prm.thickness;
#elif _SSILVB_THICKNESS_MODEL == 2
    return abs(smp.thickness); // its surface's extent across the screen, capped (SSILVB/Thickness.fxh)
#else
    return SSILVB_GrowingThickness(prm.thickness, smp.position.z);
#endif
}

// Whether `smp`, a sample beyond the search sphere, occludes the part of the line from the previous sample inside
// it (_SSILVB_RADIUS_CLIP): that sample occluded, and, at 2, this one comes no further from the camera than the
// thickness (a floor in front of a wall, one surface, where the continuity test would not join them; a far
// object beyond a floor's last sample inside recedes, and is not joined).
bool SSILVB_VisibilityCrossing(SSILVB_Visibility v, SSILVB_Sample smp, SSILVB_Params prm)
{
#if _SSILVB_RADIUS_CLIP >= 2
    return v.prevAbove && smp.position.z - v.prevZ <= SSILVB_SampleThickness(smp, prm);
#elif _SSILVB_RADIUS_CLIP
    return v.prevZ < SSILVB_NO_SAMPLE_Z && v.prevAbove;
#else
    return false;
#endif
}

// The sectors of `lit` that no earlier sample lit, now lit: the mask of lit sectors keeps them, or, without it
// (_SSILVB_FAR_HORIZON 0), the occluded ones are the lit ones (`mask`, which the caller then takes them into).
uint SSILVB_NewlyLit(inout SSILVB_Visibility v, uint lit)
{
#if _SSILVB_LIGHT_MASK
    uint newBits = lit & ~v.litMask;
    v.litMask |= lit;
    return newBits;
#else
    return lit & ~v.mask;
#endif
}

// A sample above the tangent plane: occludes the sectors between its front and back faces, and those between
// it and the previous sample when both lie on one surface. Returns whether it lights a sector no earlier sample
// did; `light` is the weight of its radiance in the slice's indirect light (that newly lit share).
bool SSILVB_VisibilityAdd(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Pixel px,
                          SSILVB_Params prm, out float light)
{
    float thickness = SSILVB_SampleThickness(smp, prm);
    // In this order, the connection test first, then the back face, then the front face: each takes its inputs'
    // last reads, so that the sample's depth, thickness and distance are not held through the sector coordinates'
    // arithmetic (the other order, faces first, held 3 registers more there; with the march's sample made in its
    // order too, AO alone 36 VGPRs on GCN where it was 40, and 7 waves per SIMD where 6, GTAO's; bit-identical).
    // Connected samples. Screen-space surfaces are continuous between samples of one object: occlude the
    // angles between them too, where a sample alone would leave the gap unlit. One object: closer in depth
    // than the thickness, or no steeper than `continuity` over their lateral distance. The second test
    // matters with sparse samples: the steps grow with distance, and a wall rising from the pixel's floor or
    // seen at a grazing angle changes depth by more than the thickness from one sample to the next. A thin
    // object well in front of a far one, at the lateral distances of neighbouring samples, stays apart.
    // (Unconnected samples, the paper's: mean AO error 0.0349 against 0.0298 at commit 2c84ce5.)
    // The lateral distance is (smp.dist - v.prevDist) z / focalPx in view units at the sample's depth;
    // distances are kept times continuity / focalPx (prm.continuityPx), so a sample costs no division.
    float dist = smp.dist * prm.continuityPx;
#if _SSILVB_THICKNESS_SIDES && SSILVB_THICKNESS_WIDE_SIGN
    // A board seen face-on (wider than the cap, thinner than it by the side-face bound, SSILVB/Thickness.fxh): under
    // sparse samples one sample may be all that lands on it, and its sliver covers little of what the board hides
    // from below. Its back face lies as deep as the surface it stands for spans: _SSILVB_SIDE_FOOTPRINT times the
    // depth a surface receding at the joins' slope spans over the lateral distance from the previous sample (dist
    // is kept times continuity / focalPx), up to the cap; the joins keep its own thickness (README, "Boards seen
    // face-on"). A wide surface's sample carries the cap exactly (the DepthThickness pass's, SSILVB_BackCap, from the
    // same depth), a board's less: the same arithmetic leaves the first as it is, so no test tells them apart (6 VALU
    // per sample on RDNA2; the test cost 2 more).
    float capZ = SSILVB_BackCap(prm.thickness, smp.position.z);
    float backThickness = smp.thickness < 0.0 ? min(capZ, max(thickness, _SSILVB_SIDE_FOOTPRINT *
                                                              (dist - v.prevDist) * smp.position.z)) : thickness;
#elif defined(_SSILVB_WIDE_FOOTPRINT) && SSILVB_THICKNESS_WIDE_SIGN
    // An experiment (SSILVB/Settings.fxh): a wide surface's sample stands for the surface over its step from the
    // previous sample beyond the cap, up to z; the joins keep its own thickness
    float backThickness = smp.thickness < 0.0 ? max(thickness, min(smp.position.z, _SSILVB_WIDE_FOOTPRINT *
                                                                   (dist - v.prevDist) * smp.position.z)) : thickness;
#else
    float backThickness = thickness;
#endif
    // A farther sample joins at its own slope (_SSILVB_CONTINUITY_RECEDING; at its default 1 this folds away).
    float slope = smp.position.z > v.prevZ ? _SSILVB_CONTINUITY_RECEDING : 1.0;
    // A nearer sample of a surface wider than the thickness's cap joins at _SSILVB_CONTINUITY_WIDE times the slope:
    // a face rising towards the camera (a box, a step, a wall at a grazing angle), where the joins pay, and never a
    // thin object, which the estimate takes as narrower than the cap. Not a farther one: the wall behind a pole is
    // wide, and its first sample would join the pole's last (columns' AO error doubled so; README, "Joins of wide
    // surfaces"). The estimate's sign says which surface is wide (SSILVB_THICKNESS_WIDE_SIGN).
#if SSILVB_THICKNESS_WIDE_SIGN
    slope = smp.position.z <= v.prevZ && smp.thickness < 0.0 ? _SSILVB_CONTINUITY_WIDE : slope;
#endif
    // Joined within the thickness times _SSILVB_THICKNESS_JOIN (at its default 1 this folds away).
#if _SSILVB_THICKNESS_MODEL == 2 && defined(_SSILVB_BACK_GROWTH)
    // Wide surfaces' back faces lie deeper than the growing model's (_SSILVB_BACK_GROWTH), their joins do not: a wall
    // taken 1 m thick would join a pole 0.9 m in front of it (3 VALU per sample on RDNA2)
    float joinThickness = min(thickness, SSILVB_GrowingThickness(prm.thickness, smp.position.z));
#else
    float joinThickness = thickness;
#endif
    bool connected = abs(smp.position.z - v.prevZ) <= max(_SSILVB_THICKNESS_JOIN * joinThickness,
                                                          (dist - v.prevDist) * smp.position.z * slope);
    // The previous sample's coordinate where connected, or -2: the range below takes min(..., |joined|) and
    // max(..., joined), so -2 leaves both ends to the faces (coordinates lie in [0, 1]). Taken here, the test's
    // result is a select at once; a select on uF, which comes later, kept the comparison's two operands instead.
    float joined = connected ? v.prevU : -2.0;
    // The back face lies along the pixel's view vector (the paper): back - P = delta - V thickness, in
    // scalars. (Along the sample's own view ray, as Blender and GT-VBAO do, measured the same: 0.0299
    // against 0.0298 at commit 2c84ce5, and this way samples below the tangent plane skip all bitmask work.)
    // b2 needs no guard before its rsqrt: the back face lies on the sample's screen ray, a texel or more off the
    // pixel's, so b2 is at least (z / focalPx)^2, far above what rounding takes away (1 VALU per sample).
    float b2 = smp.d2 + backThickness * (backThickness - 2.0 * smp.dV);
    // The front face by its elevation, the back face by its angle from V (dot(back - P, V) = dV - thickness), or
    // the edge where it lies below the tangent plane (V lies in the slice: dot(V, N) / projLen = cos n). That
    // test on the elevation, not on the angle, keeps a back face just under an open plane at the edge.
    float uB = SSILVB_SectorCoordView(v, s, (smp.dV - backThickness) * rsqrt(b2));
    uB = smp.dN < backThickness * s.cosN ? SSILVB_SideEdge(smp.side) : uB;
    float uF = SSILVB_SectorCoord(v, s, smp.c, smp.cosV, smp.side); // c in (0, 1] here
#if _SSILVB_RADIUS_CLIP == 1
    if (smp.crossing)
    {
        // Beyond the sphere (_SSILVB_RADIUS_CLIP): only the line from the previous sample towards this one, up to
        // the sphere: from the previous sample's coordinate part way to this one's, by where the squared distance
        // reaches the radius's (a far sample adds next to nothing). Where one surface, or where this sample comes
        // towards the camera (a floor in front of a wall: too steep for the continuity test, and one surface).
        float lambda = saturate((prm.giRadius2 - v.prevD2) / max(smp.d2 - v.prevD2, 1e-20));
        bool joins = connected || smp.position.z <= v.prevZ + thickness;
        uF = joins ? v.prevU + lambda * (uF - v.prevU) : v.prevU;
        uB = uF;
        joined = v.prevU;
    }
#elif _SSILVB_RADIUS_CLIP >= 2
    // Beyond the sphere (_SSILVB_RADIUS_CLIP 2): the line from the previous sample half way to this one, where the
    // sphere's edge lies on average (no held distance and no division; 1 VALU for the midpoint)
    float mid = 0.5 * (v.prevU + uF);
    uF = smp.crossing ? mid : uF;
    uB = smp.crossing ? v.prevU : uB;
    joined = (connected || smp.crossing) ? v.prevU : -2.0;
#endif
    float lo = min(min(uF, uB), abs(joined)), hi = max(max(uF, uB), joined);
    v.prevU = uF;
#if _SSILVB_RADIUS_CLIP == 1
    v.prevAbove = true;
#elif _SSILVB_RADIUS_CLIP >= 2
    v.prevAbove = !smp.crossing;
#endif
    uint bits = SSILVB_SectorMask(lo, hi, prm.cover);
#if _SSILVB_LIGHT_MASK
    // Beyond the AO radius a sample lights every sector from its front face down to the side's edge, not only
    // its bitmask's. Below a far sample its bitmask leaves open directions that look behind it, at surfaces the
    // frame does not show (`ssilvb capture bounce`: a tenth of the bounce, in the median capture); with a thin
    // bitmask their light came only from farther samples seen past it, and most was lost (the median bias of
    // indirect light at Medium over the 26 bench captures, 8 m radius: -0.622 so, -0.509 this way; README, "Where
    // the bounce comes from"). Its own radiance is the estimate of what it hides. Directional ambient still sees
    // the bitmask, hence a third mask: ambient seeing the horizons, or only the AO radius's bitmask, made the
    // frame worse (tried, not kept). The horizon's bits without the general SectorMask: lo = u, hi = 1 on side
    // +1 (bits x..31) and lo = 0, hi = u on side -1 (bits 0..x-1), x found as SectorMask rounds each end; one
    // shift, where x = 32 must give no bits (a shift by 32 is undefined). On RDNA2 9 VALU per sample and the
    // mask's register (88 VGPRs against 80, 10 waves per SIMD against 12, until the light was summed per sample:
    // SSILVB_Gather).
    uint x = uint(uF * 32.0 + (smp.side > 0.0 ? prm.cover.x : prm.cover.y));
    uint above = x < 32u ? 0xFFFFFFFFu << x : 0u;
    uint lit = smp.near ? bits : (smp.side > 0.0 ? above : ~above);
#else
    uint lit = bits;
#endif
    uint newBits = SSILVB_NewlyLit(v, lit);
    light = float(SSILVB_CountBits(newBits)) / 32.0;
    v.mask |= bits;
    if (smp.near)
        v.aoMask |= bits;
    return newBits != 0u;
}

// The sector coordinate of the front face of `smp`, the sample at the screen's edge, cut at the tangent plane (a
// sample below it starts there).
float SSILVB_SectorCoordEdge(SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp)
{
    return smp.dN > 0.0 ? SSILVB_SectorCoord(v, s, smp.c, smp.cosV, smp.side) : SSILVB_SideEdge(smp.side);
}

// The directions from the front face of `smp`, the sample at the screen's edge, to direction D of the slice plane
// (along V and ortho), which its surface's continuation beyond the screen occludes (SSILVB_EdgePlane): occluded
// for directional ambient and lit, not for AO. Returns the newly lit share (the weight of the sample's radiance).
// The line's points turn from the sample's direction towards V (`towardV`, the sign of Q x D) or away from it, by
// less than half a turn: towards V they end at D, cut at V where D lies on the other side of it; away from it at D
// or, where D lies below the tangent plane, at the tangent plane, which the line crosses. (A test that skipped every
// D below the tangent plane took all the sectors between the sample and the tangent plane for a D just above it and
// none for one just below, on either side of V: replacing the fast acos by the library's moved lamp-room's
// directional ambient by up to 0.49 on 7 % of its pixels.)
float SSILVB_VisibilityBeyond(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Params prm,
                              float2 D, bool towardV)
{
    // D above the tangent plane: D . (cos n, sin n) > 0, by the side's factors (kCos = -side sideB), which are held
    bool above = D.x * (-smp.side * v.sideB) + D.y * s.kSin > 0.0;
    float x = towardV ? SSILVB_SideCosV(D, smp.side) : SSILVB_CosV(D);
    float uD = towardV || above ? SSILVB_SectorCoordView(v, s, x) : SSILVB_SideEdge(smp.side);
    float uF = SSILVB_SectorCoordEdge(v, s, smp);
    uint bits = SSILVB_SectorMask(min(uF, uD), max(uF, uD), prm.cover);
    uint newBits = SSILVB_NewlyLit(v, bits);
    v.mask |= bits;
    return float(SSILVB_CountBits(newBits)) / 32.0;
}

// The directions from a to b of the slice plane (along V and ortho, from the pixel), the continuation beyond the
// screen of the surface at its edge inside the AO radius (SSILVB_EdgePlane, _SSILVB_EDGE_PLANE_AO): occluded for AO,
// and for directional ambient where `ambient` (a constant): not where the plane for light runs, which occludes the
// directional ambient of its whole line and lights what it occludes, so that the composite takes from the ambient
// light exactly where it gives the plane's light back (tests/shaders/test_lighting.py). a is the edge sample `smp`
// itself unless `entered` (the line enters the radius's circle beyond it); a direction on the other side of V is cut
// at V.
void SSILVB_VisibilityBeyondAO(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Params prm,
                               float2 a, float2 b, bool entered, bool ambient)
{
    float xa = SSILVB_SideCosV(a, smp.side);
    float xb = SSILVB_SideCosV(b, smp.side);
    float ua = entered ? SSILVB_SectorCoordView(v, s, xa) : SSILVB_SectorCoordEdge(v, s, smp);
    float ub = SSILVB_SectorCoordView(v, s, xb);
    uint bits = SSILVB_SectorMask(min(ua, ub), max(ua, ub), prm.cover);
    if (ambient)
        v.mask |= bits;
    v.aoMask |= bits;
}

// No later sample can change anything (the AO mask is full, so the other is too).
bool SSILVB_VisibilityFull(SSILVB_Visibility v)
{
    return v.aoMask == 0xFFFFFFFFu;
}

// The slice's cosine-weighted mass M = cos n + n sin n, after its march: from the sector coordinates' factors, which
// the march holds (0.5 cos n / M and 0.5 sin n / M; sideB is the first of them, signed by the side).
float SSILVB_VisibilityMass(SSILVB_Visibility v, SSILVB_Slice s)
{
    return 0.5 * rsqrt(v.sideB * v.sideB + s.kSin * s.kSin);
}

// The slice's AO: its unoccluded cosine-weighted share within the AO radius.
float SSILVB_VisibilityAO(SSILVB_Visibility v, SSILVB_Slice s)
{
    return 1.0 - float(SSILVB_CountBits(v.aoMask)) / 32.0;
}

// The unoccluded share of sub-region k of 4 (quarters of the cosine-weighted slice), within the indirect
// radius: directions not occluded there keep the ambient light, the others receive the indirect light.
float SSILVB_VisibilityUnset(SSILVB_Visibility v, SSILVB_Slice s, int k)
{
    return 1.0 - float(SSILVB_CountBits(v.mask & (0xFFu << uint(8 * k)))) / 8.0;
}

#endif // _SSILVB_BITMASK_FXH

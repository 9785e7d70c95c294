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

// h(c) = acos(c) + c sqrt(1 - c^2) for c in [0, 1], the one term of the slice CDF that depends on the angle
// (SSILVB_SectorCoord). As sqrt(1 - c) times a quartic fitted by least squares to it: |error| < 3.4e-5, half
// SSILVB_FastAcos's alone.
float SSILVB_AngleTerm(float c)
{
    float p = (((0.0303635 * c - 0.1372514) * c + 0.57805063) * c + 0.78665445) * c + 1.57076246;
    return p * sqrt(1.0 - c);
}

// Sector coordinate in [0, 1] (0 at the -ortho edge of the half circle, 1 at the +ortho edge) of the
// direction with elevation cosine c = cos(t - n) on side `side`: the slice CDF at t = n + side acos(c).
// GTAO's arc integral there, 0.25 (-cos(2t - n) + cos n + 2t sin n), expands with cos 2a = 2c^2 - 1 and
// sin 2a = 2c sqrt(1 - c^2) (a = acos c) into
//     0.5 (cos n (1 - c^2) + n sin n + side sin n (acos c + c sqrt(1 - c^2))),
// one h(c) (SSILVB_AngleTerm) and no angle: the slice's factors (SSILVB_MakeSlice) carry cos n, sin n and 1 / M.
float SSILVB_SectorCoord(SSILVB_Slice s, float c, float side)
{
    c = saturate(c); // below the tangent plane is the edge of the half circle
    float arc = s.kCos * (1.0 - c * c) + s.kN + side * s.kSin * SSILVB_AngleTerm(c);
    // The CDF's piece: t <= 0 (the -ortho side of the view vector) subtracts the arc. Both pieces agree at
    // t = 0, so the test needs no precision there.
    bool before = side < 0.0 ? (s.n <= 0.0 || c <= s.cosN) : (s.n < 0.0 && c >= s.cosN);
    return saturate(before ? s.kBelow - arc : s.kBelow + arc);
}

// Bits of the sectors covered by [u0, u1], rounded: a sector is taken when at least half of it is covered
// (the talk's most consistent choice; ceil darkened open planes to AO 0.98, floor gave 0.0351 against 0.0298
// at commit 2c84ce5). Start and count follow Blender's correction of the paper's Algorithm 1
// (eevee_horizon_scan_lib.glsl), and a full mask never shifts by 32 (undefined in HLSL and GLSL).
uint SSILVB_SectorMask(float u0, float u1)
{
    float a = round(u0 * 32.0), b = round(u1 * 32.0);
    if (b <= a)
        return 0u;
    // count in [1, 32]: 2 << (count - 1) wraps to 0 at 32, so the full mask needs no test of its own
    uint count = uint(b - a);
    return ((2u << (count - 1u)) - 1u) << uint(a);
}

// ---- The representation's interface (the same in SSILVB/Horizons.fxh) -----------------------------------------

// Light arrives through this representation (the march fetches normals and colour for it).
#define SSILVB_VISIBILITY_LIGHTS 1

struct SSILVB_Visibility
{
    uint mask;   // occluded within the indirect radius: what indirect light and directional ambient see
    uint aoMask; // occluded within the AO radius (a subset of mask)
    // Connected samples: the previous sample on this side (prevU -1: none to connect to), its depth and its
    // screen distance from the pixel.
    float prevU;
    float prevZ;
    float prevDist;
};

SSILVB_Visibility SSILVB_VisibilityBegin(SSILVB_Slice s)
{
    SSILVB_Visibility v;
    v.mask = 0u;
    v.aoMask = 0u;
    v.prevU = -1.0; v.prevZ = 0.0; v.prevDist = 0.0;
    return v;
}

void SSILVB_VisibilityBeginSide(inout SSILVB_Visibility v)
{
    v.prevU = -1.0; v.prevZ = 0.0; v.prevDist = 0.0;
}

// A sample outside the search sphere (sky included): nothing to connect the next one to. (Its depth and
// distance are kept as every sample's are, unread while prevU < 0: one assignment on every path costs no
// selects.)
void SSILVB_VisibilityGap(inout SSILVB_Visibility v, SSILVB_Sample smp)
{
    v.prevU = -1.0;
    v.prevZ = smp.position.z;
    v.prevDist = smp.dist;
}

// A sample below the pixel's tangent plane (its back face lower still: it occludes nothing). The next
// sample may connect to it, at the horizon.
void SSILVB_VisibilityBelow(inout SSILVB_Visibility v, SSILVB_Sample smp)
{
    v.prevU = 0.5 + 0.5 * smp.side;
    v.prevZ = smp.position.z;
    v.prevDist = smp.dist;
}

// A sample above the tangent plane: occludes the sectors between its front and back faces, and those between
// it and the previous sample when both lie on one surface. Returns whether it occludes a sector no earlier
// sample did; `light` is the weight of its radiance in the slice's indirect light (the newly occluded share).
bool SSILVB_VisibilityAdd(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Pixel px,
                          SSILVB_Params prm, out float light)
{
#if _SSILVB_THICKNESS_MODEL == 0
    float thickness = prm.thickness;
#else
    // Grows with distance, from the Thickness setting up (GT-VBGI's idea): far objects are big objects.
    float thickness = max(prm.thickness, _SSILVB_THICKNESS_GROWTH * smp.position.z);
#endif
    // The back face lies along the pixel's view vector (the paper): back - P = delta - V thickness, in
    // scalars. (Along the sample's own view ray, as Blender and GT-VBAO do, measured the same: 0.0299
    // against 0.0298 at commit 2c84ce5, and this way samples below the tangent plane skip all bitmask work.)
    float b2 = smp.d2 - 2.0 * thickness * dot(smp.delta, px.V) + thickness * thickness;
    float cB = clamp((smp.dN - thickness * px.VdotN) * rsqrt(max(b2, 1e-20)) * s.invProjLen, -1.0, 1.0);
    float uF = SSILVB_SectorCoord(s, smp.c, smp.side);
    float uB = cB <= 0.0 ? 0.5 + 0.5 * smp.side : SSILVB_SectorCoord(s, cB, smp.side); // below: the edge
    float lo = min(uF, uB), hi = max(uF, uB);
    // Connected samples. Screen-space surfaces are continuous between samples of one object: occlude the
    // angles between them too, where a sample alone would leave the gap unlit. One object: closer in depth
    // than the thickness, or no steeper than `continuity` over their lateral distance. The second test
    // matters with sparse samples: the steps grow with distance, and a wall rising from the pixel's floor or
    // seen at a grazing angle changes depth by more than the thickness from one sample to the next. A thin
    // object well in front of a far one, at the lateral distances of neighbouring samples, stays apart.
    // (Unconnected samples, the paper's: mean AO error 0.0349 against 0.0298 at commit 2c84ce5.)
    // Both sides times focalPx: the lateral distance (smp.dist - v.prevDist) z / focalPx in view units at the
    // sample's depth, without a division per sample.
    float lateralPx = (smp.dist - v.prevDist) * smp.position.z;
    if (v.prevU >= 0.0
        && abs(smp.position.z - v.prevZ) * prm.focalPx <= max(thickness * prm.focalPx, prm.continuity * lateralPx))
    {
        lo = min(lo, v.prevU);
        hi = max(hi, v.prevU);
    }
    v.prevU = uF;
    v.prevZ = smp.position.z;
    v.prevDist = smp.dist;
    uint bits = SSILVB_SectorMask(lo, hi);
    uint newBits = bits & ~v.mask;
    light = float(SSILVB_CountBits(newBits)) / 32.0;
    v.mask |= bits;
    if (smp.near)
        v.aoMask |= bits;
    return newBits != 0u;
}

// No later sample can change anything (the AO mask is full, so the other is too).
bool SSILVB_VisibilityFull(SSILVB_Visibility v)
{
    return v.aoMask == 0xFFFFFFFFu;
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

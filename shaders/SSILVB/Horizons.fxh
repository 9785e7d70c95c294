// SSILVB/Horizons.fxh: two horizon angles per slice, the visibility representation of the baselines, with the
// interface of SSILVB/Bitmask.fxh, so that the bench compares the representation and nothing else:
//   _SSILVB_VISIBILITY 1  GTAO (Jimenez, Wu, Pesce, Jarabo, "Practical Realtime Strategies for Accurate
//                        Indirect Occlusion", 2016): everything below a horizon is occluded, no light;
//   _SSILVB_VISIBILITY 2  HBIL (B. Mayaux, "Horizon-Based Indirect Lighting", 2018): a sample that raises the
//                        horizon lights the arc between the previous horizon and its own.
#ifndef _SSILVB_HORIZONS_FXH
#define _SSILVB_HORIZONS_FXH

#include "Settings.fxh"
#include "Sampling.fxh"
#include "Thickness.fxh"

#if _SSILVB_VISIBILITY == 2
  #define SSILVB_VISIBILITY_LIGHTS 1
#else
  #define SSILVB_VISIBILITY_LIGHTS 0
#endif

struct SSILVB_Visibility
{
    float hPos; // slice angle of the horizon on the +ortho side, within the indirect radius
    float hNeg; // and on the -ortho side
    float aoPos; // the same within the AO radius
    float aoNeg;
#if _SSILVB_RADIUS_CLIP
    // The radius clip (SSILVB/Bitmask.fxh's, for a like-for-like comparison): the previous sample on this side, its
    // horizon angle, depth and squared distance, and whether it lay inside the sphere above the tangent plane.
    float prevT;
    float prevZ;
    float prevD2;
    bool prevAbove;
#endif
};

SSILVB_Visibility SSILVB_VisibilityBegin(SSILVB_Slice s)
{
    SSILVB_Visibility v;
    v.hPos = s.n + SSILVB_HALF_PI; // horizons start at the hemisphere's edge
    v.hNeg = s.n - SSILVB_HALF_PI;
    v.aoPos = v.hPos;
    v.aoNeg = v.hNeg;
#if _SSILVB_RADIUS_CLIP
    v.prevT = 0.0; v.prevZ = 0.0; v.prevD2 = 0.0; v.prevAbove = false;
#endif
    return v;
}

void SSILVB_VisibilityBeginSide(inout SSILVB_Visibility v, SSILVB_Slice s, float side)
{
#if _SSILVB_RADIUS_CLIP
    v.prevAbove = false;
#endif
}

void SSILVB_VisibilityBelow(inout SSILVB_Visibility v, SSILVB_Sample smp)
{
#if _SSILVB_RADIUS_CLIP
    v.prevAbove = false;
#endif
}

void SSILVB_VisibilityNext(inout SSILVB_Visibility v, SSILVB_Sample smp, SSILVB_Params prm, bool inside)
{
#if _SSILVB_RADIUS_CLIP
    v.prevZ = smp.position.z;
    v.prevD2 = smp.d2;
#endif
}

// The radius clip: a sample beyond the sphere after one inside it above the tangent plane raises the horizon part
// way from that one's angle to its own, by where the squared distance reaches the radius's, where it comes no
// further from the camera than the growing thickness (horizons have no connection test: they take every surface
// as going on below its sample).
bool SSILVB_VisibilityCrossing(SSILVB_Visibility v, SSILVB_Sample smp, SSILVB_Params prm)
{
#if _SSILVB_RADIUS_CLIP
    return v.prevAbove && smp.position.z - v.prevZ <= SSILVB_GrowingThickness(prm.thickness, smp.position.z);
#else
    return false;
#endif
}

// A sample counts only when it raises the horizon on its side.
bool SSILVB_VisibilityAdd(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Pixel px,
                          SSILVB_Params prm, out float light)
{
    // Within the half circle, on the side of the projected normal the direction lies: between the view vector and
    // the normal, where both c and dot(w, V) exceed cos n, the elevation's angle counts back towards the view vector
    // (SSILVB_SectorCoord has the same; commit cfe8d6d took every direction as beyond the normal, and put such a
    // horizon at its mirror image across the normal: AO too bright under overhangs).
    float a = SSILVB_FastAcos(smp.c); // c in [0, 1]
    float tC = s.n + smp.side * (min(smp.c, smp.cosV) > s.cosN ? -a : a);
#if _SSILVB_RADIUS_CLIP
    if (smp.crossing)
        tC = v.prevT + saturate((prm.giRadius2 - v.prevD2) / max(smp.d2 - v.prevD2, 1e-20)) * (tC - v.prevT);
    v.prevT = tC;
    v.prevAbove = !smp.crossing;
#endif
    float old = smp.side > 0.0 ? v.hPos : v.hNeg;
    bool raises = smp.side > 0.0 ? tC < v.hPos : tC > v.hNeg;
    light = 0.0;
    if (raises)
    {
#if _SSILVB_VISIBILITY == 2
        light = abs(SSILVB_Arc(s, old) - SSILVB_Arc(s, tC)) / max(s.mass, 1e-6);
#endif
        if (smp.side > 0.0) v.hPos = tC; else v.hNeg = tC;
    }
    if (smp.near)
    {
        if (smp.side > 0.0) v.aoPos = min(v.aoPos, tC); else v.aoNeg = max(v.aoNeg, tC);
    }
    return raises;
}

// The continuation beyond the screen of the surface at its edge (SSILVB_EdgePlane) raises the side's horizon to
// direction D of the slice plane (along V and ortho; cut at V), lighting the arc it adds, as a sample would (AO keeps
// its own horizons). A D below the tangent plane lies beyond the hemisphere's edge, where no horizon rises.
float SSILVB_VisibilityBeyond(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Params prm,
                              float2 D, bool towardV)
{
    // Cut at V only where the line turns towards V (SSILVB/Bitmask.fxh's SSILVB_VisibilityBeyond); turning away from
    // it, a D below the tangent plane stays below the horizon
    float x = towardV ? SSILVB_SideCosV(D, smp.side) : SSILVB_CosV(D);
    float tD = smp.side * SSILVB_FastAcos(x);
    float old = smp.side > 0.0 ? v.hPos : v.hNeg;
    if (smp.side > 0.0 ? tD >= v.hPos : tD <= v.hNeg)
        return 0.0;
    if (smp.side > 0.0) v.hPos = tD; else v.hNeg = tD;
    return abs(SSILVB_Arc(s, old) - SSILVB_Arc(s, tD)) / max(s.mass, 1e-6);
}

// The same for AO (SSILVB/Bitmask.fxh's SSILVB_VisibilityBeyondAO): the AO horizon rises to the higher of the two
// directions (the edge sample's own rose it already where a is the sample), and where `ambient` the ambient horizon
// too.
void SSILVB_VisibilityBeyondAO(inout SSILVB_Visibility v, SSILVB_Slice s, SSILVB_Sample smp, SSILVB_Params prm,
                               float2 a, float2 b, bool entered, bool ambient)
{
    float xa = SSILVB_SideCosV(a, smp.side);
    float xb = SSILVB_SideCosV(b, smp.side);
    float t = smp.side * SSILVB_FastAcos(max(xb, entered ? xa : -1.0));
    if (smp.side > 0.0) v.aoPos = min(v.aoPos, t); else v.aoNeg = max(v.aoNeg, t);
    if (ambient)
    {
        if (smp.side > 0.0) v.hPos = min(v.hPos, t); else v.hNeg = max(v.hNeg, t);
    }
}

bool SSILVB_VisibilityFull(SSILVB_Visibility v)
{
    return false;
}

// The slice's cosine-weighted mass, after its march (held for SSILVB_VisibilityAO).
float SSILVB_VisibilityMass(SSILVB_Visibility v, SSILVB_Slice s)
{
    return s.mass;
}

float SSILVB_VisibilityAO(SSILVB_Visibility v, SSILVB_Slice s)
{
    return saturate((SSILVB_Arc(s, v.aoPos) + SSILVB_Arc(s, v.aoNeg)) / max(s.mass, 1e-6));
}

// The unoccluded share of sub-region k of 4: the part of the quarter [k/4, (k+1)/4] of the cosine-weighted
// slice that lies between the horizons of the indirect radius.
float SSILVB_VisibilityUnset(SSILVB_Visibility v, SSILVB_Slice s, int k)
{
    float u0 = SSILVB_CosineCDF(s, v.hNeg), u1 = SSILVB_CosineCDF(s, v.hPos);
    return saturate((min(u1, (k + 1) * 0.25) - max(u0, k * 0.25)) * 4.0);
}

#endif // _SSILVB_HORIZONS_FXH

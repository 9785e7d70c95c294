// SSILVB/Sampling.fxh: what every visibility representation shares (the bitmask, and the GTAO and HBIL
// baselines), so that the bench compares the representation and nothing else: per-pixel noise, slice
// directions, the slice frame, and the distribution of steps along a slice.
//
// The slice's cosine-weighted measure (SSILVB_Arc, SSILVB_CosineCDF, SSILVB_CosineAngle) lives here too:
// the bitmask's sectors and the horizons' AO both integrate it.
#ifndef _SSILVB_SAMPLING_FXH
#define _SSILVB_SAMPLING_FXH

#include "Settings.fxh"

static const float SSILVB_PI = 3.14159265;
static const float SSILVB_HALF_PI = 1.57079633;

// Interleaved gradient noise (J. Jimenez, "Next Generation Post Processing in Call of Duty: Advanced
// Warfare", SIGGRAPH 2014): cheap, well spread over a pixel neighbourhood, which the spatial denoiser averages.
float SSILVB_IGN(float2 pixel)
{
    return frac(52.9829189 * frac(dot(pixel, float2(0.06711056, 0.00583715))));
}

// Two decorrelated noise values per pixel: slice rotation and step jitter (the talk's fix for banding).
// Locally IGN is a lattice, frac(a . p) with a = 52.98 (0.0671, 0.0058) mod 1 = (0.556, 0.309) cycles per pixel,
// and a pixel's AO depends on both values together, so its error carries their sum and difference frequencies.
// The jitter's IGN reads the pixel turned by 90 degrees, lattice b = (0.309, -0.556): the lowest of those, a + b
// and a - b, are 0.28 cycles per pixel, which the denoiser's 5 x 5 kernel keeps 2 % of. The jitter read at p.yx
// before (b = (0.309, 0.556)) put a + b at (-0.135, -0.135): diagonal stripes 5.2 px apart, which the denoiser
// of then kept 35 % of, the stripe pattern in the AO at Medium (README, "Noise").
float2 SSILVB_Noise(float2 pixel, int frame)
{
    float2 p = pixel + float(frame % 64) * float2(5.588238, 5.588238);
    return float2(SSILVB_IGN(p), SSILVB_IGN(float2(1021.0 - p.y, p.x + 17.0)));
}

// The settings of the slice pass, as the including effect sets them.
struct SSILVB_Params
{
    int slices;
    int steps;          // per side, within the AO radius
    int farSteps;       // per side, between the AO radius and the indirect radius (indirect light only)
    float radius;       // AO radius, view-space units
    float giRadius;     // indirect radius, view-space units, >= radius
    float radius2;      // the radii squared (SSILVB_IntegrateSlices)
    float giRadius2;
    float thickness;    // view-space units
    float continuity;   // depth change per unit of lateral distance that still joins two samples
    float continuityPx; // continuity / focalPx (set by SSILVB_IntegrateSlices)
    float power;        // step distribution exponent
    float2 cover;       // the share of a sector that takes it, and 1 - it (SSILVB_SectorCover; set by
                        // SSILVB_IntegrateSlices)
    float focalPx;      // pixels per unit of x / z at depth 1: 0.5 * height / tan(fovY / 2)
    float2 pixelSize;   // uv size of one full-resolution pixel
    float2 tanHalfFov;
    float nearPlane;    // the camera's near plane (SSILVB_IsSky)
    float roughness;    // GGX alpha = roughness^2
    int frame;
};

// The pixel whose slices are marched.
struct SSILVB_Pixel
{
    float3 P;           // view-space position
    float3 N;           // view-space normal; during a slice's march, over the slice's projLen (SSILVB_IntegrateSlices)
    float3 V;           // unit vector towards the eye: -P invLen
    float invLen;       // 1 / |P|
};

// A depth sample seen from the pixel.
struct SSILVB_Sample
{
    float3 position;    // view space
    float3 delta;       // position - P
    float d2;           // |delta|^2
    float3 w;           // unit direction from the pixel to the sample
    float dV;           // dot(delta, V)
    float cosV;         // dot(w, V): the cosine of the direction's angle from the view vector
    float dN;           // dot(delta, N) / projLen: the sample's height above the tangent plane, per unit of
                        // the slice's projected normal (px.N is over projLen during the march)
    float c;            // elevation cosine of the direction w above the tangent plane: cos(t - n), 0 below it
    float dist;         // screen distance from the pixel, pixels
    float side;         // +1 or -1: which side of the slice
    bool near;          // within the AO radius (it occludes for AO, not only for indirect light)
#if _SSILVB_RADIUS_CLIP
    bool crossing;      // beyond the search sphere, the previous sample inside it (_SSILVB_RADIUS_CLIP)
#endif
#if _SSILVB_THICKNESS_PASS
    float thickness;    // its surface's thickness (_SSILVB_THICKNESS_MODEL 2, SSILVB/Thickness.fxh)
#endif
};

// One slice: the plane through the eye, the pixel and a screen direction.
struct SSILVB_Slice
{
    float2 dirUV;     // screen direction in uv units per pixel (v down)
    float3 ortho;     // unit vector in the slice plane, orthogonal to the view vector, towards dirUV
    float n;          // signed angle of the projected normal from the view vector (towards ortho > 0)
    float cosN;
    float sinN;
    float projLen;    // length of the normal projected into the slice plane
    float invProjLen;
    float mass;       // cosine-weighted measure of the half circle [n - pi/2, n + pi/2]: cos n + n sin n
    float invMass;
    float below;      // the part of it on the -ortho side of the view vector, [n - pi/2, 0]
    // The bitmask's sector coordinates (SSILVB_SectorCoord) take two factors of the slice:
    float kCos;       // 0.5 cos n / M
    float kSin;       // 0.5 sin n / M
};

// The cosine from V of direction X of the slice plane (coordinates along V and ortho).
float SSILVB_CosV(float2 X)
{
    return X.x * rsqrt(max(dot(X, X), 1e-20));
}

// The same for a side's directions: X on the other side of V is cut at V (cosine 1). The representations'
// directions beyond the screen's edge (SSILVB_VisibilityBeyond, SSILVB_VisibilityBeyondAO) take it.
float SSILVB_SideCosV(float2 X, float side)
{
    return X.y * side < 0.0 ? 1.0 : SSILVB_CosV(X);
}

// acos with |error| < 6.8e-5 rad (Abramowitz and Stegun, Handbook of Mathematical Functions, 4.4.45): a
// hundredth of a 32-sector bitmask's sector, and cheaper than the library acos on every host.
float SSILVB_FastAcos(float x)
{
    float a = abs(x);
    float r = (((-0.0187293 * a + 0.0742610) * a - 0.2121144) * a + 1.5707288) * sqrt(1.0 - a);
    return x >= 0.0 ? r : SSILVB_PI - r;
}

// Slice `phi` (radians, screen space) at a pixel with view vector V (unit, pixel to eye) and normal N.
// The construction follows GTAO (Jimenez et al. 2016, "Practical Realtime Strategies for Accurate Indirect
// Occlusion", and XeGTAO's XeGTAO.hlsli).
SSILVB_Slice SSILVB_MakeSlice(float phi, float3 V, float3 N, float2 pixelSize)
{
    SSILVB_Slice s;
    float2 d = float2(cos(phi), sin(phi));
    s.dirUV = float2(d.x, -d.y) * pixelSize;          // view y is up, uv v is down
    float3 dirV = float3(d, 0.0);
    float3 ortho = dirV - dot(dirV, V) * V;
    s.ortho = ortho * rsqrt(max(dot(ortho, ortho), 1e-20));
    float3 axis = cross(s.ortho, V);                  // unit: ortho and V are orthonormal
    float3 projN = N - axis * dot(N, axis);
    s.projLen = length(projN);
    s.invProjLen = 1.0 / max(s.projLen, 1e-6);
    s.cosN = saturate(dot(projN, V) / max(s.projLen, 1e-20));
    s.n = (dot(s.ortho, projN) < 0.0 ? -1.0 : 1.0) * SSILVB_FastAcos(s.cosN);
    s.sinN = sin(s.n);
    s.mass = s.cosN + s.n * s.sinN;
    s.invMass = 1.0 / max(s.mass, 1e-6);
    s.below = 0.25 * (2.0 * s.cosN + (2.0 * s.n - SSILVB_PI) * s.sinN);
    s.kCos = 0.5 * s.cosN * s.invMass;
    s.kSin = 0.5 * s.sinN * s.invMass;
    return s;
}

// The steps along one side of a slice: `steps` within the AO radius, then `farSteps` out to the indirect
// radius (indirect light only). Power-law distribution (XeGTAO's sample distribution power, Bevy: quadratic)
// puts more samples near the pixel; per-pixel jitter in [0, 1) moves them between pixels, which removes the
// banding the talk describes. The first sample is at least a pixel away: the pixel itself carries no
// occlusion. Per pixel, so that a step evaluates one power law and no division.
struct SSILVB_Steps
{
    int steps;
    float jitter;
    float nearSpan;   // pixels from the first step (1 px) to the AO radius (at least 1 px)
    float nearScale;  // nearSpan / steps^power: step j lies (j + jitter)^power nearScale pixels past the first
    float farScale;   // the same for the far steps, from the AO radius to the indirect radius
};

SSILVB_Steps SSILVB_MakeSteps(int steps, int farSteps, float radiusPx, float giRadiusPx, float jitter, float power)
{
    SSILVB_Steps st;
    st.steps = steps;
    st.jitter = jitter;
    st.nearSpan = max(radiusPx - 1.0, 0.0);
    st.nearScale = st.nearSpan * pow(float(max(steps, 1)), -power);
    st.farScale = max(giRadiusPx - 1.0 - st.nearSpan, 0.0) * pow(float(max(farSteps, 1)), -power);
    return st;
}

// Distance in pixels of step j (0-based) of one side: the AO radius's steps, then the far ones. The power law
// ((j + jitter) / steps)^power of the span, with the division taken into the span once per pixel (nearScale,
// farScale): a register and an instruction fewer per sample than scaling each step.
float SSILVB_StepDistance(SSILVB_Steps st, int j, float power)
{
    bool far = j >= st.steps;
    float t = pow(float(far ? j - st.steps : j) + st.jitter, power);
    // The far steps start where the near ones end, 1 + nearSpan: two spans are all a pixel keeps.
    return 1.0 + (far ? st.nearSpan + t * st.farScale : t * st.nearScale);
}

// Cosine-weighted mass of the slice from n - pi/2 to t: GTAO's arc integral (XeGTAO's iarc), signed so that
// the mass between two angles a, b on the same side of the view vector is |Arc(a) - Arc(b)|.
float SSILVB_Arc(SSILVB_Slice s, float t)
{
    return 0.25 * (-cos(2.0 * t - s.n) + s.cosN + 2.0 * t * s.sinN);
}

// The slice's cumulative cosine-weighted distribution at angle t, in [0, 1].
float SSILVB_CosineCDF(SSILVB_Slice s, float t)
{
    t = clamp(t, s.n - SSILVB_HALF_PI, s.n + SSILVB_HALF_PI);
    // The piece [n - pi/2, 0] has mass Arc(n - pi/2); beyond 0 add Arc(t), before it subtract Arc(t).
    return saturate((t <= 0.0 ? s.below - SSILVB_Arc(s, t) : s.below + SSILVB_Arc(s, t)) / max(s.mass, 1e-6));
}

// Slice angle at cosine-distribution coordinate u (inverse of SSILVB_CosineCDF), by bisection. The
// distribution depends on the slice's normal angle n alone, so the quantiles the directional ambient needs are
// a table of n (SSILVB_QUANTILE_TABLE_SIZE entries, the Quantiles pass), made once per frame with 20 steps
// (pi / 2^20 of error) instead of 6 steps per slice and sub-region (24 cosines per slice).
float SSILVB_CosineAngle(SSILVB_Slice s, float u)
{
    float lo = s.n - SSILVB_HALF_PI, hi = s.n + SSILVB_HALF_PI;
    [loop] for (int i = 0; i < 20; i++)
    {
        float mid = 0.5 * (lo + hi);
        if (SSILVB_CosineCDF(s, mid) < u) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
}

// The table's entries: normal angles from -pi/2 to pi/2 at texel centres, (i + 0.5) / size of the way.
static const int SSILVB_QUANTILE_TABLE_SIZE = 64;

// A slice with only what its cosine-weighted measure needs (the table's entries): normal angle n.
SSILVB_Slice SSILVB_SliceOfAngle(float n)
{
    SSILVB_Slice s;
    s.dirUV = 0.0;
    s.ortho = 0.0;
    s.projLen = 1.0;
    s.invProjLen = 1.0;
    s.n = n;
    s.cosN = cos(n);
    s.sinN = sin(n);
    s.mass = s.cosN + s.n * s.sinN;
    s.invMass = 1.0 / max(s.mass, 1e-6);
    s.below = 0.25 * (2.0 * s.cosN + (2.0 * s.n - SSILVB_PI) * s.sinN);
    s.kCos = 0.5 * s.cosN * s.invMass;
    s.kSin = 0.5 * s.sinN * s.invMass;
    return s;
}

// Samples further than 2^SSILVB_DEPTH_MIP_OFFSET pixels read coarser depth mips (XeGTAO uses 3.3).
static const float SSILVB_DEPTH_MIP_OFFSET = 3.0;

// floor(log2 x) for x >= 0 (-127 at 0), read from the float's exponent: no transcendental. The offset above is
// a whole number, so the levels below are floor(clamp(log2 x - offset, ...)), exactly (v_log_f32 is not exact).
float SSILVB_FloorLog2(float x)
{
    return float(int((asuint(x) >> 23) & 0xFFu) - 127);
}

// The view-depth mip a sample `dist` pixels from the pixel reads.
float SSILVB_DepthLod(float dist)
{
#if SSILVB_DEPTH_MIPS == 1
    return 0.0; // (a clamp to [0, 0] the compiler keeps, for a NaN's sake)
#else
    return clamp(SSILVB_FloorLog2(dist) - SSILVB_DEPTH_MIP_OFFSET, 0.0, float(SSILVB_DEPTH_MIPS - 1));
#endif
}

// `uv` moved to the centre of the texel it reads in mip `lod` (as XeGTAO rounds its offsets): a depth placed
// at another screen position than its own puts a grazing plane in front of itself.
float2 SSILVB_TexelCentre(float2 uv, float lod, float2 pixelSize)
{
    // The mip's size as the runtime makes it, floor(size / 2^lod), by an integer shift: the full size is a
    // constant, and the shift costs less than the exp2 and two reciprocals of the float form.
    float2 mipSize = float2(int2(round(1.0 / pixelSize)) >> int(lod));
    return (floor(uv * mipSize) + 0.5) / mipSize;
}

// The full-resolution texel at the centre of the mip-`lod` texel that `uv` falls in (_SSILVB_DEPTH_FILTER 1):
// the centre lies on a corner between full-resolution texels, so take the one up and left of it, by a margin
// that no rounding crosses.
float2 SSILVB_CentreTexel(float2 uv, float lod, float2 pixelSize)
{
#if SSILVB_DEPTH_MIPS == 1
    return SSILVB_TexelCentre(uv, 0.0, pixelSize); // one level: the sample's own texel (4 VALU fewer than below)
#else
    float2 centre = SSILVB_TexelCentre(uv, lod, pixelSize) / pixelSize; // in full-resolution pixels
    return (floor(centre - (lod > 0.0 ? 0.25 : 0.0)) + 0.5) * pixelSize;
#endif
}

// The radiance mip a sample reads: a far sample's light is the mean over its footprint, whichever depth it
// reads (with SSILVB_DEPTH_MIPS 1, full-resolution depth and filtered light; with the default 5, the same level
// as its depth).
float SSILVB_RadianceLod(float dist)
{
    return clamp(SSILVB_FloorLog2(dist) - SSILVB_DEPTH_MIP_OFFSET, 0.0, 4.0);
}

#endif // _SSILVB_SAMPLING_FXH

// SSILVB/Bitmask.fxh: the visibility bitmask of one slice (Therrien, Levesque, Gilet 2023).
//
// 32 sectors split the half circle of the slice around the projected normal, [n - pi/2, n + pi/2]. A depth
// sample occludes the sectors between its front face and its back face (the front pushed back by a
// thickness); AO is the unset fraction; a sample lights only the sectors it newly occludes.
//
// Sector distribution (SSILVB_SECTORS):
//   0 cosine (default): sectors of equal cosine-weighted measure. The slice's share of the projected
//     hemisphere at angle t is cos(t - n) |sin t| (GTAO's slice integrand), whose integral over the half
//     circle is M = cos n + n sin n; sector coordinates are its normalised integral (the slice CDF, as in
//     M. Salm's GT-VBAO). Unset bits / 32 is then the cosine-weighted visibility, and a fully lit slice of
//     radiance L gives exactly L: no separate N.w term, no 2/pi hidden in an intensity constant.
//   1 uniform: sectors uniform in angle (the paper); AO is the unset fraction of angle, and indirect light
//     carries the explicit cosine term, normalised by the same M.
//
// Version history
//   1  first version.
#ifndef SSILVB_BITMASK_FXH
#define SSILVB_BITMASK_FXH
#define SSILVB_BITMASK_VERSION 1

#ifndef SSILVB_SECTORS
  #define SSILVB_SECTORS 0
#endif
#ifndef SSILVB_ROUNDING
  #define SSILVB_ROUNDING 0
#endif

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

// Sector coordinate in [0, 1] (0 at the -ortho edge of the half circle, 1 at the +ortho edge) of the
// direction with elevation cosine c = cos(t - n) on side `side`. The cosine distribution is evaluated from
// c without another trigonometric call: cos(2t - n) = (2c^2 - 1) cos n - 2 c sin(t - n) sin n.
float SSILVB_SectorCoord(SSILVB_Slice s, float c, float side)
{
    c = saturate(c); // below the tangent plane is the edge of the half circle
    float t = s.n + side * SSILVB_FastAcos(c);
#if SSILVB_SECTORS == 0
    float sinTN = side * sqrt(1.0 - c * c);
    float cos2 = (2.0 * c * c - 1.0) * s.cosN - 2.0 * c * sinTN * s.sinN;
    float arc = 0.25 * (-cos2 + s.cosN + 2.0 * t * s.sinN);
    return saturate((t <= 0.0 ? s.below - arc : s.below + arc) * s.invMass);
#else
    return saturate((t - s.n + SSILVB_HALF_PI) / SSILVB_PI);
#endif
}

// Bits of the sectors covered by [u0, u1]. SSILVB_ROUNDING: 0 round (a sector is taken when at least half
// of it is covered: the talk's most consistent choice), 1 ceil (touched: the authors' Unity code),
// 2 floor (covered entirely). Start and count follow Blender's correction of the paper's Algorithm 1
// (eevee_horizon_scan_lib.glsl), and a full mask never shifts by 32 (undefined in HLSL and GLSL).
uint SSILVB_SectorMask(float u0, float u1)
{
#if SSILVB_ROUNDING == 0
    float a = round(u0 * 32.0), b = round(u1 * 32.0);
#elif SSILVB_ROUNDING == 1
    float a = floor(u0 * 32.0), b = ceil(u1 * 32.0);
#else
    float a = ceil(u0 * 32.0), b = floor(u1 * 32.0);
#endif
    if (b <= a)
        return 0u;
    uint count = uint(b - a);
    return count >= 32u ? 0xFFFFFFFFu : ((1u << count) - 1u) << uint(a);
}

// Slice angle at cosine-distribution coordinate u (inverse of SSILVB_CosineCDF), by bisection: used once
// per slice and sub-region to find the sub-region's centre direction. Six steps leave pi / 64 of error,
// plenty for an ambient lookup direction.
float SSILVB_CosineAngle(SSILVB_Slice s, float u)
{
    float lo = s.n - SSILVB_HALF_PI, hi = s.n + SSILVB_HALF_PI;
    [unroll] for (int i = 0; i < 6; i++)
    {
        float mid = 0.5 * (lo + hi);
        if (SSILVB_CosineCDF(s, mid) < u) lo = mid; else hi = mid;
    }
    return 0.5 * (lo + hi);
}

// Slice angle at sector coordinate u (inverse of SSILVB_SectorCoord).
float SSILVB_SectorAngle(SSILVB_Slice s, float u)
{
#if SSILVB_SECTORS == 0
    return SSILVB_CosineAngle(s, u);
#else
    return s.n - SSILVB_HALF_PI + u * SSILVB_PI;
#endif
}

// Weight of light arriving through `bits` newly occluded sectors from the direction at slice angle t with
// elevation cosine c = cos(t - n) (see the header comment).
float SSILVB_SectorLightWeight(SSILVB_Slice s, uint bits, float t, float c)
{
#if SSILVB_SECTORS == 0
    return float(SSILVB_CountBits(bits)) / 32.0;
#else
    return float(SSILVB_CountBits(bits)) / 32.0 * SSILVB_PI * saturate(c) * abs(sin(t)) / max(s.mass, 1e-6);
#endif
}

#endif // SSILVB_BITMASK_FXH

// SSILVB/Slices.fxh: the slice pass. Per pixel, S slices in noise-rotated screen directions, each marched
// both ways with jittered power-law steps up to a radius in view-space units. From the same samples:
//   AO (cosine-weighted visibility), directional occlusion of ambient light (4 sub-regions of the mask,
//   each weighting an ambient lookup in its centre direction), indirect diffuse light (a sample lights only
//   the sectors it newly occludes) and, with SSILVB_FEATURES >= 3, rough GGX specular from the same samples.
//
// SSILVB_VISIBILITY selects the representation, everything else staying equal (for the bench):
//   0 visibility bitmask (this effect), 1 GTAO horizons (Jimenez et al. 2016), 2 HBIL horizons with
//   indirect light between successive horizons (Mayaux 2018).
//
// The including file provides the accessors (FidelityFX style: the core never touches resources):
//   float  SSILVB_FetchViewZ(float2 uv, float lod);
//   float3 SSILVB_FetchNormal(float2 uv);
//   float3 SSILVB_FetchRadiance(float2 uv, float lod);      // only with SSILVB_FEATURES >= 2
//   float3 SSILVB_AmbientRadiance(float3 w, float3 P);      // only with SSILVB_FEATURES >= 1
//
// Slices are weighted by |projected normal| * M (their share of the cosine-weighted hemisphere), so that
// AO = 1 under open sky and a fully lit hemisphere of radiance L gives indirect light L (normalised
// irradiance E / pi), for every representation.
//
// Version history
//   1  first version.
#ifndef SSILVB_SLICES_FXH
#define SSILVB_SLICES_FXH
#define SSILVB_SLICES_VERSION 1

#ifndef SSILVB_VISIBILITY
  #define SSILVB_VISIBILITY 0
#endif
#ifndef SSILVB_FEATURES
  #define SSILVB_FEATURES 2
#endif
#ifndef SSILVB_BACKFACE
  #define SSILVB_BACKFACE 0
#endif
#ifndef SSILVB_THICKNESS_MODEL
  #define SSILVB_THICKNESS_MODEL 1
#endif
#ifndef SSILVB_SKIP_FULLMASK
  #define SSILVB_SKIP_FULLMASK 1
#endif
#ifndef SSILVB_SKIP_NONEW
  #define SSILVB_SKIP_NONEW 1
#endif
#ifndef SSILVB_SKIP_TINY
  #define SSILVB_SKIP_TINY 1
#endif
#ifndef SSILVB_DEPTH_MIPS
  #define SSILVB_DEPTH_MIPS 5
#endif
// 1 (default): connect consecutive samples of one surface, so that the angles between them are occluded
// and lit too. Two samples are one surface when their depths differ by at most the thickness, or by at most
// `continuity` times their lateral distance (a surface no steeper than that). Measured over the bundled
// captures at Medium: mean AO error 0.0349 unconnected, 0.0340 with the thickness test alone, 0.0298 with
// continuity 3 (pole 0.0033, GTAO 0.0218); no cost.
#ifndef SSILVB_CONNECT
  #define SSILVB_CONNECT 1
#endif
// 1: the fetch-only twin of the slice pass, for the bench's roofline (not an image).
#ifndef SSILVB_FETCH_ONLY
  #define SSILVB_FETCH_ONLY 0
#endif

// Samples further than 2^SSILVB_DEPTH_MIP_OFFSET pixels read coarser depth mips (XeGTAO uses 3.3).
static const float SSILVB_DEPTH_MIP_OFFSET = 3.0;

struct SSILVB_Params
{
    int slices;
    int steps;          // per side
    float radius;       // view-space units
    float thickness;    // view-space units
    float continuity;   // depth change per unit of lateral distance that still joins two samples (CONNECT)
    float power;        // step distribution exponent
    float focalPx;      // pixels per unit of x / z at depth 1: 0.5 * height / tan(fovY / 2)
    float2 pixelSize;   // uv size of one full-resolution pixel
    float2 tanHalfFov;
    float roughness;    // GGX alpha = roughness^2
    int frame;
};

struct SSILVB_Lighting
{
    float ao;
    float3 indirect;
    float3 ambient;      // occluded ambient, cosine-weighted (E / pi)
    float3 ambientOpen;  // the same lookups unoccluded
    float3 specular;
    float4 debug;        // rejected, occlusion-only, contributing sample fractions; mask occupancy
    float4 skips;        // pixel skipped as sky, pixel skipped for a tiny radius; fractions of samples not
                         // taken because the mask was full and because they fell off screen
};

SSILVB_Lighting SSILVB_Unoccluded()
{
    SSILVB_Lighting r;
    r.ao = 1.0; r.indirect = 0.0; r.ambient = 1.0; r.ambientOpen = 1.0; r.specular = 0.0; r.debug = 0.0;
    r.skips = 0.0;
    return r;
}

// Whether a sample with normal Ns shows the pixel the side the camera sees, seen along wF (pixel to sample).
// A Lambertian surface's radiance does not depend on the direction it is seen from, so the radiance the
// camera sees is what the pixel receives: no cosine here (the sectors carry the pixel's cosine). Only back
// sides are rejected, softly, since normals reconstructed at creases and silhouettes lean by tens of degrees.
float SSILVB_Facing(float3 Ns, float3 wF)
{
    return saturate(1.0 - 4.0 * dot(Ns, wF));
}

// GGX normal distribution (Walter et al. 2007), alpha = roughness^2.
float SSILVB_GGX(float NdotH, float alpha)
{
    float a2 = alpha * alpha;
    float d = NdotH * NdotH * (a2 - 1.0) + 1.0;
    return a2 / (SSILVB_PI * d * d + 1e-7);
}

SSILVB_Lighting SSILVB_IntegrateSlices(float2 uv, float2 pixel, float3 P, float3 N, SSILVB_Params prm)
{
    SSILVB_Lighting r = SSILVB_Unoccluded();
    float3 V = -P * rsqrt(dot(P, P));
    float VdotN = dot(V, N);
    float radiusPx = prm.radius * prm.focalPx / P.z;
#if SSILVB_SKIP_TINY
    if (radiusPx < 1.0) // the search radius covers no other pixel: nothing can occlude
    {
        r.skips.y = 1.0;
        return r;
    }
#endif
    float2 noise = SSILVB_Noise(pixel, prm.frame);
    float R2 = prm.radius * prm.radius;
    float wSum = 0.0, aoSum = 0.0;
    float3 giSum = 0.0, ambSum = 0.0, openSum = 0.0, specSum = 0.0;
    float nRejected = 0.0, nOcclusionOnly = 0.0, nContributing = 0.0, occupancy = 0.0;
    float nFull = 0.0, nOff = 0.0, fetched = 0.0;
    float3 R = reflect(-V, N);
    float alpha = max(prm.roughness * prm.roughness, 0.02);

    [loop] for (int i = 0; i < prm.slices; i++)
    {
        float phi = (float(i) + noise.x) * SSILVB_PI / float(prm.slices);
        SSILVB_Slice s = SSILVB_MakeSlice(phi, V, N, prm.pixelSize);
        float w = s.projLen * s.mass;
        float3 gi = 0.0, spec = 0.0;
#if SSILVB_VISIBILITY == 0
        uint mask = 0u;
#else
        float hPos = s.n + SSILVB_HALF_PI, hNeg = s.n - SSILVB_HALF_PI; // horizons start at the hemisphere edge
#endif
        bool full = false;
        [loop] for (int side = 0; side < 2 && !full; side++)
        {
            float sgn = side == 0 ? 1.0 : -1.0;
#if SSILVB_VISIBILITY == 0 && SSILVB_CONNECT
            // The previous sample on this side (prevU -1: none to connect to), its depth and screen distance.
            float prevU = -1.0, prevZ = 0.0, prevDist = 0.0;
#endif
            [loop] for (int j = 0; j < prm.steps; j++)
            {
                float dist = SSILVB_StepDistance(j, prm.steps, noise.y, radiusPx, prm.power);
                float2 suv = uv + sgn * s.dirUV * dist;
                if (any(suv < 0.0) || any(suv > 1.0))
                {
                    nOff += float(prm.steps - j);
                    break; // off screen: nothing further along this side is known
                }
                // Coarser depth for far samples. Every sample is moved to the centre of the texel it reads
                // (as XeGTAO rounds its offsets): a depth placed at another screen position than its own puts
                // a grazing plane in front of itself.
                float lod = floor(clamp(log2(dist) - SSILVB_DEPTH_MIP_OFFSET, 0.0, float(SSILVB_DEPTH_MIPS - 1)));
                float2 mipSize = floor(1.0 / (prm.pixelSize * exp2(lod)));
                suv = (floor(suv * mipSize) + 0.5) / mipSize;
#if SSILVB_FETCH_ONLY
                // The roofline twin: the same depth fetches (and, with indirect light, a normal and a colour
                // fetch for every sample: an upper bound), none of the math.
                fetched += SSILVB_FetchViewZ(suv, lod);
  #if SSILVB_FEATURES >= 2
                fetched += SSILVB_FetchNormal(suv).x + SSILVB_FetchRadiance(suv, lod).x;
  #endif
                continue;
#endif
                float3 Ps = SSILVB_ViewPosition(suv, SSILVB_FetchViewZ(suv, lod), prm.tanHalfFov);
                float3 delta = Ps - P;
                float d2 = dot(delta, delta);
                if (!(d2 <= R2) || d2 < 1e-12)
                {
#if SSILVB_VISIBILITY == 0 && SSILVB_CONNECT
                    prevU = -1.0;
#endif
                    continue; // outside the search sphere (sky included), or the pixel itself
                }
                float invD = rsqrt(d2);
                float3 wF = delta * invD;
                float dN = dot(delta, N);
                float cF = clamp(dN * invD * s.invProjLen, -1.0, 1.0); // SSILVB_Elevation(s, N, wF)
#if SSILVB_VISIBILITY != 0 || SSILVB_BACKFACE == 0
                if (cF <= 0.0)
                {
  #if SSILVB_VISIBILITY == 0 && SSILVB_CONNECT
                    prevU = 0.5 + 0.5 * sgn; // on the horizon, for the next sample to connect to
                    prevZ = Ps.z;
                    prevDist = dist;
  #endif
                    continue; // below the tangent plane, and its back face lower still: it cannot occlude
                }
#endif
#if SSILVB_VISIBILITY == 0
  #if SSILVB_THICKNESS_MODEL == 0
                float thickness = prm.thickness;
  #else
                // Grows with distance, from the Thickness setting up (GT-VBGI's idea): far objects are big
                // objects. Measured on the bundled captures: mean AO error 0.034 against 0.043 for constant.
                float thickness = max(prm.thickness, 0.1 * Ps.z);
  #endif
  #if SSILVB_BACKFACE == 0
                // Along the pixel's view vector: back - P = delta - V thickness, in scalars.
                float b2 = d2 - 2.0 * thickness * dot(delta, V) + thickness * thickness;
                float cB = clamp((dN - thickness * VdotN) * rsqrt(max(b2, 1e-20)) * s.invProjLen, -1.0, 1.0);
  #else
                float3 back = Ps + Ps * (thickness * rsqrt(dot(Ps, Ps))); // along the sample's own view ray
                float cB = SSILVB_Elevation(s, N, normalize(back - P));
  #endif
                float uF = SSILVB_SectorCoord(s, cF, sgn);
                float uB = cB <= 0.0 ? 0.5 + 0.5 * sgn : SSILVB_SectorCoord(s, cB, sgn); // below: the edge
                float lo = min(uF, uB), hi = max(uF, uB);
  #if SSILVB_CONNECT
                // Screen-space surfaces are continuous between samples of one object: occlude the angles
                // between them too, where a sample alone would leave the gap unlit. One object: closer in
                // depth than the thickness, or no steeper than `continuity` over their lateral distance.
                // The second test matters with sparse samples: the steps grow with distance, and a wall
                // rising from the pixel's floor or seen at a grazing angle changes depth by more than the
                // thickness from one sample to the next. A thin object well in front of a far one, at the
                // lateral distances of neighbouring samples, stays apart.
                float lateral = (dist - prevDist) * Ps.z / prm.focalPx; // view units at the sample's depth
                if (prevU >= 0.0 && abs(Ps.z - prevZ) <= max(thickness, prm.continuity * lateral))
                {
                    lo = min(lo, prevU);
                    hi = max(hi, prevU);
                }
                prevU = uF;
                prevZ = Ps.z;
                prevDist = dist;
  #endif
                uint bits = SSILVB_SectorMask(lo, hi);
                uint newBits = bits & ~mask;
  #if SSILVB_FEATURES >= 2
    #if SSILVB_SKIP_NONEW
                if (newBits != 0u) // no new sector: no light can arrive through it, skip fetches and math
    #endif
                {
                    float facing = SSILVB_Facing(SSILVB_FetchNormal(suv), wF);
                    float3 L = SSILVB_FetchRadiance(suv, lod) * facing;
                    float lw = SSILVB_SectorLightWeight(s, newBits, SSILVB_SliceAngle(s, cF, sgn), cF);
                    gi += lw * L;
    #if SSILVB_FEATURES >= 3
                    float3 H = normalize(V + wF);
                    spec += lw * L * SSILVB_GGX(saturate(dot(N, H)), alpha);
    #endif
                    nOcclusionOnly += newBits != 0u && facing == 0.0 ? 1.0 : 0.0;
                    nContributing += newBits != 0u && facing > 0.0 ? 1.0 : 0.0;
                }
  #endif
                nRejected += newBits == 0u ? 1.0 : 0.0;
                mask |= bits;
  #if SSILVB_SKIP_FULLMASK
                if (mask == 0xFFFFFFFFu) // no later sample can change anything
                {
                    full = true;
                    nFull += float(prm.steps - j - 1 + (side == 0 ? prm.steps : 0));
                    break;
                }
  #endif
#else
                // Horizon methods: a sample counts only when it raises the horizon on its side.
                float tC = SSILVB_SliceAngle(s, max(cF, 0.0), sgn); // within the half circle
                float old = sgn > 0.0 ? hPos : hNeg;
                bool raises = sgn > 0.0 ? tC < hPos : tC > hNeg;
                if (raises)
                {
  #if SSILVB_VISIBILITY == 2 && SSILVB_FEATURES >= 2
                    // HBIL: the sample's light fills the arc between the previous horizon and its own.
                    float facing = SSILVB_Facing(SSILVB_FetchNormal(suv), wF);
                    float lw = abs(SSILVB_Arc(s, old) - SSILVB_Arc(s, tC)) / max(s.mass, 1e-6);
                    float3 L = SSILVB_FetchRadiance(suv, lod) * facing;
                    gi += lw * L;
    #if SSILVB_FEATURES >= 3
                    spec += lw * L * SSILVB_GGX(saturate(dot(N, normalize(V + wF))), alpha);
    #endif
  #endif
                    if (sgn > 0.0) hPos = tC; else hNeg = tC;
                }
#endif
            }
        }

#if SSILVB_VISIBILITY == 0
        float sliceAO = 1.0 - float(SSILVB_CountBits(mask)) / 32.0;
        occupancy += float(SSILVB_CountBits(mask)) / 32.0;
#else
        float sliceAO = saturate((SSILVB_Arc(s, hPos) + SSILVB_Arc(s, hNeg)) / max(s.mass, 1e-6));
        occupancy += 1.0 - sliceAO;
#endif
        aoSum += w * sliceAO;
        giSum += w * gi;
        wSum += w;

#if SSILVB_FEATURES >= 1
        // Directional ambient: 4 sub-regions, each lit from its centre direction by its unset fraction.
        float3 amb = 0.0, open = 0.0;
        float specNorm = 0.0;
        [unroll] for (int k = 0; k < 4; k++)
        {
  #if SSILVB_VISIBILITY == 0
            float tk = SSILVB_SectorAngle(s, (float(k) + 0.5) * 0.25);
  #else
            float tk = SSILVB_CosineAngle(s, (float(k) + 0.5) * 0.25);
  #endif
            float3 wk = cos(tk) * V + sin(tk) * s.ortho;
            float3 Lk = SSILVB_AmbientRadiance(wk, P);
  #if SSILVB_VISIBILITY == 0
            float unset = 1.0 - float(SSILVB_CountBits(mask & (0xFFu << uint(8 * k)))) / 8.0;
  #else
            float u0 = SSILVB_CosineCDF(s, hNeg), u1 = SSILVB_CosineCDF(s, hPos);
            float unset = saturate((min(u1, (k + 1) * 0.25) - max(u0, k * 0.25)) * 4.0);
  #endif
            amb += unset * Lk * 0.25;
            open += Lk * 0.25;
            specNorm += SSILVB_GGX(saturate(dot(N, normalize(V + wk))), alpha) * 0.25;
        }
        ambSum += w * amb;
        openSum += w * open;
  #if SSILVB_FEATURES >= 3
        specSum += w * spec / max(specNorm, 1e-6);
  #endif
#endif
    }

#if SSILVB_FETCH_ONLY
    r.ao = frac(fetched); // keeps the fetches alive
    return r;
#endif
    float rw = wSum > 0.0 ? 1.0 / wSum : 0.0;
    r.ao = wSum > 0.0 ? aoSum * rw : 1.0;
    r.indirect = giSum * rw;
#if SSILVB_FEATURES >= 1
    r.ambient = ambSum * rw;
    r.ambientOpen = openSum * rw;
#endif
    r.specular = specSum * rw;
    float n = max(float(prm.slices * prm.steps * 2), 1.0);
    r.debug = float4(nRejected / n, nOcclusionOnly / n, nContributing / n, occupancy / max(float(prm.slices), 1.0));
    r.skips = float4(0.0, 0.0, nFull / n, nOff / n);
    return r;
}

#endif // SSILVB_SLICES_FXH

// SSILVB/Slices.fxh: the slice pass. Per pixel, S slices in noise-rotated screen directions, each marched
// both ways with jittered power-law steps up to a radius in view-space units. From the same samples:
//   AO (cosine-weighted visibility), directional occlusion of ambient light (4 sub-regions of the slice,
//   each weighting an ambient lookup in its centre direction), indirect diffuse light (a sample lights only
//   what it newly occludes) and, with SSILVB_FEATURES >= 3, rough GGX specular from the same samples.
//
// The march is shared; what a sample occludes is the visibility representation's, one header each with the
// same interface (SSILVB_Visibility*): SSILVB/Bitmask.fxh (this effect) or SSILVB/Horizons.fxh (the GTAO and
// HBIL baselines), chosen by _SSILVB_VISIBILITY. To change the march, edit SSILVB_MarchSlice (where samples
// go) and SSILVB_Gather (what one sample does); to change what a sample occludes, edit the representation.
//
// The including file provides the accessors (FidelityFX style: the core never touches resources):
//   float  SSILVB_FetchViewZ(float2 uv, float lod);
//   float2 SSILVB_FetchDepthThickness(float2 uv, float lod); // view z and thickness (_SSILVB_THICKNESS_PASS only)
//   float3 SSILVB_FetchNormal(float2 uv);
//   float3 SSILVB_FetchRadiance(float2 uv, float lod);      // only with SSILVB_FEATURES >= 1
//   SSILVB_AmbientSlice SSILVB_AmbientBegin(float3 P, float invLen, float3 ortho, float2 tanHalfFov); // per slice,
//   float3 SSILVB_AmbientAlong(SSILVB_AmbientSlice a, float cosT, float sinT); // then ambient light arriving along
//          cosT V + sinT ortho (only with SSILVB_FEATURES >= 1)
//   bool   SSILVB_AmbientIsConstant();                      // the same from every direction (a uniform test)
//   float3 SSILVB_AmbientConstant();                        // and then that light
//   void   SSILVB_FetchQuantiles(float n, out float4 cosT, out float4 sinT); // the 4 sub-regions' centre
//          directions of a slice with normal angle n, as cos and sin of their angles (SSILVB_CosineAngle's table)
//
// Slices are weighted by |projected normal| * M (their share of the cosine-weighted hemisphere), so that
// AO = 1 under open sky and a fully lit hemisphere of radiance L gives indirect light L (normalised
// irradiance E / pi), for every representation.
#ifndef _SSILVB_SLICES_FXH
#define _SSILVB_SLICES_FXH

#include "Settings.fxh"
#include "Depth.fxh"
#include "Sampling.fxh"
#if _SSILVB_VISIBILITY == 0
  #include "Bitmask.fxh"
#else
  #include "Horizons.fxh"
#endif
#include "Roofline.fxh"

// Light is gathered: indirect light (SSILVB_FEATURES >= 2) through a representation that lights (not GTAO's).
#if SSILVB_FEATURES >= 2 && SSILVB_VISIBILITY_LIGHTS
  #define _SSILVB_GATHERS_LIGHT 1
#else
  #define _SSILVB_GATHERS_LIGHT 0
#endif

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

// Sample counts for the debug views and the bench's skip figures (SSILVB_DEBUG 1); not part of the image.
struct SSILVB_Counts
{
    float rejected;      // above the tangent plane, but occluding nothing new (the talk's cyan)
    float occlusionOnly; // occluding something new, but facing away: no light (red)
    float contributing;  // occluding something new and lit (dark)
    float occupancy;     // sum over slices of the occluded share
    float full;          // samples not taken because the slice was fully occluded
    float off;           // samples not taken because they fell off screen
};

// Whether a sample with normal Ns shows the pixel the side the camera sees, seen along w (pixel to sample).
// A Lambertian surface's radiance does not depend on the direction it is seen from, so the radiance the
// camera sees is what the pixel receives: no cosine here (the sectors carry the pixel's cosine; SSRT3's
// second cosine would count the form factor twice). Only back sides are rejected, softly, since normals
// reconstructed at creases and silhouettes lean by tens of degrees.
float SSILVB_Facing(float3 Ns, float3 w)
{
    return saturate(1.0 - 4.0 * dot(Ns, w));
}

// GGX normal distribution (Walter et al. 2007), alpha = roughness^2.
float SSILVB_GGX(float NdotH, float alpha)
{
    float a2 = alpha * alpha;
    float d = NdotH * NdotH * (a2 - 1.0) + 1.0;
    return a2 / (SSILVB_PI * d * d + 1e-7);
}

// The depth sample at `suv` (a texel centre of depth mip `lod`), `dist` pixels along side `sgn`, seen from the pixel.
SSILVB_Sample SSILVB_MakeSample(SSILVB_Pixel px, SSILVB_Params prm, float2 suv, float lod, float dist, float sgn)
{
    SSILVB_Sample smp;
#if _SSILVB_THICKNESS_PASS
    float2 zt = SSILVB_FetchDepthThickness(suv, lod); // one fetch (SSILVB/Thickness.fxh)
    smp.position = SSILVB_ViewPosition(suv, zt.x, prm.tanHalfFov);
    smp.thickness = zt.y;
#else
    smp.position = SSILVB_ViewPosition(suv, SSILVB_FetchViewZ(suv, lod), prm.tanHalfFov);
#endif
    smp.delta = smp.position - px.P;
    smp.d2 = dot(smp.delta, smp.delta);
    smp.dist = dist;
    smp.side = sgn;
#if !_SSILVB_GATHERS_LIGHT
    smp.near = true; // the search radius is the AO radius (SSILVB_IntegrateSlices)
#else
    smp.near = smp.d2 <= prm.radius2;
#endif
    // dot(delta, V) from P, which is held anyway (SSILVB_IntegrateSlices), here, where delta is: held until the
    // bitmask read it, delta was 2 registers more at the march's peak. Both dot products before the reciprocal
    // distance: delta's last read is the second, so it is not held alongside invD and what invD scales (the other
    // order was a register more at the march's peak, on GCN for AO alone and on RDNA2 for HBIL: 72 VGPRs, not 80).
    smp.dV = -dot(smp.delta, px.P) * px.invLen;
    smp.dN = dot(smp.delta, px.N); // px.N is over projLen here (SSILVB_IntegrateSlices)
    float invD = rsqrt(max(smp.d2, 1e-12));
    smp.w = smp.delta * invD;
    smp.cosV = smp.dV * invD;
    // The elevation: a direction in the slice at angle t has dot(w, N) = projLen cos(t - n), so this is
    // cos(t - n). Samples sit at texel centres, slightly off the slice plane; measured by elevation every sample of
    // a plane lies exactly on its horizon, where acos(dot(w, V)) would lift in-plane samples above it (false
    // occlusion on every tilted plane). In [0, 1], since only samples above the tangent plane read it (a clamp to
    // [0, 1] is free on AMD, one to [-1, 1] an instruction).
    smp.c = saturate(smp.dN * invD);
    return smp;
}

// One depth sample of slice s: what it occludes, and the light it brings: added to the pixel's sum `gi` with the
// slice's weight w, and to the slice's own `spec`.
void SSILVB_Gather(inout SSILVB_Visibility vis, inout float3 gi, inout float3 spec, inout SSILVB_Counts count,
                   SSILVB_Slice s, SSILVB_Pixel px, SSILVB_Params prm, float2 suv, float lod, float dist, float sgn,
                   float w)
{
    SSILVB_Sample smp = SSILVB_MakeSample(px, prm, suv, lod, dist, sgn);
    // Outside the search sphere (sky included), or the pixel itself: it occludes nothing, and the next sample
    // connects to nothing (SSILVB_VisibilityNext). A flag, not an early return: the paths a sample takes then write
    // the visibility's state once, which measured 12 VALU less per sample on RDNA2, for every representation.
    bool inside = smp.d2 <= prm.giRadius2 && smp.d2 >= 1e-12;
    float light = 0.0;
    // Above the tangent plane: smp.c > 0, tested on smp.dN, which has its sign.
#if _SSILVB_RADIUS_CLIP
    smp.crossing = !inside && smp.d2 >= 1e-12 && SSILVB_VisibilityCrossing(vis, smp, prm);
    bool above = (inside || smp.crossing) && smp.dN > 0.0, fresh = false;
#else
    bool above = inside && smp.dN > 0.0, fresh = false;
#endif
    if (above)
        fresh = SSILVB_VisibilityAdd(vis, s, smp, px, prm, light);
    else
        SSILVB_VisibilityBelow(vis, smp); // below the tangent plane (its back face lower still), or outside
    SSILVB_VisibilityNext(vis, smp, prm, inside); // what the next sample on this side connects to
#if _SSILVB_GATHERS_LIGHT
  #if _SSILVB_SKIP_NONEW
    if (fresh) // nothing newly occluded: no light can arrive through it, skip the fetches and the math
  #endif
    {
        float facing = SSILVB_Facing(SSILVB_FetchNormal(suv), smp.w);
        float3 L = SSILVB_FetchRadiance(suv, SSILVB_RadianceLod(dist)) * facing;
        // Into the pixel's sum, not a slice's: a per-slice sum was 3 registers more through the march, and on
        // RDNA2 2 waves per SIMD fewer (88 VGPRs against 80 at default features), for 1 VALU per lit sample.
        gi += (w * light) * L;
  #if SSILVB_FEATURES >= 3
        float alpha = max(prm.roughness * prm.roughness, 0.02);
        spec += light * L * SSILVB_GGX(saturate(s.projLen * dot(px.N, normalize(px.V + smp.w))), alpha);
  #endif
        count.occlusionOnly += fresh && facing == 0.0 ? 1.0 : 0.0;
        count.contributing += fresh && facing > 0.0 ? 1.0 : 0.0;
    }
#endif
    count.rejected += above && !fresh ? 1.0 : 0.0;
}

// The plane beyond the screen's edge where there is light to gather (_SSILVB_EDGE_PLANE) and an image to make, or
// where it occludes AO within the AO radius (_SSILVB_EDGE_PLANE_AO, at every feature level).
#if _SSILVB_EDGE_PLANE && _SSILVB_GATHERS_LIGHT && !_SSILVB_FETCH_ONLY
  #define _SSILVB_EDGE_PLANE_LIGHT 1
#else
  #define _SSILVB_EDGE_PLANE_LIGHT 0
#endif
#if (_SSILVB_EDGE_PLANE_LIGHT || _SSILVB_EDGE_PLANE_AO) && !_SSILVB_FETCH_ONLY
  #define _SSILVB_EDGE_PLANE_ON 1
#else
  #define _SSILVB_EDGE_PLANE_ON 0
#endif

#if _SSILVB_EDGE_PLANE_ON
// The plane beyond the edge is taken where its line crosses the eye's ray through the edge sample at more than a
// degree: sin^2(1 degree) (SSILVB_EdgePlane).
static const float SSILVB_EDGE_PLANE_MIN_SIN2 = 3.046e-4;
// Where a side leaves the screen, the surface at the screen's edge goes on beyond it: a floor under the camera, a
// wall beside it. Its plane (the sample's position and normal) cut by the slice is a line, and the directions from
// the pixel to that line's part off screen run from the sample's own direction to the line's own: those are taken
// for directional ambient and for light, with the sample's radiance (_SSILVB_EDGE_PLANE), and, for AO, the part of
// the line inside the AO radius (_SSILVB_EDGE_PLANE_AO). Without it
// the composite removed under half of the ambient light that the truth's walls and floors beyond the screen and
// the radius take away, and added under half of their bounce (`ssilvb bench`'s frame_removed and frame_added;
// README, "What the frame lacks"). Once per side, after the march, from the edge sample's coordinates, which the
// march keeps (3 registers: on RDNA2 88 VGPRs against 80; recomputing them here from the slice instead, the
// compiler held more of that work through the march, 96).
void SSILVB_EdgePlane(inout SSILVB_Visibility vis, inout float3 gi, SSILVB_Slice s, SSILVB_Pixel px,
                      SSILVB_Params prm, float2 suv, float dist, float sgn, float w)
{
    SSILVB_Sample smp = SSILVB_MakeSample(px, prm, suv, 0.0, dist, sgn);
    // A surface, not the sky, within ten indirect radii, and its front facing the pixel; with light also below the
    // pixel's tangent plane (the line may rise through it: SSILVB_VisibilityBeyond), for AO alone above it (tested
    // before the normal is read). Nested branches, not early returns: with a return, the compiler held the
    // visibility's state of the way not taken through the march.
#if _SSILVB_EDGE_PLANE_LIGHT
    bool surface = !SSILVB_IsSky(smp.position.z, prm.nearPlane) && smp.d2 <= 100.0 * prm.giRadius2;
#else
    // (The plane for AO alone: the sky lies beyond ten AO radii; its test's threshold held a register through the
    // march)
    bool surface = smp.d2 <= 100.0 * prm.giRadius2 && smp.dN > 0.0;
#endif
    [branch] if (surface)
    {
        float3 Ns = SSILVB_FetchNormal(suv);
        [branch] if (dot(smp.delta, Ns) < 0.0)
        {
            // In the slice plane, coordinates along V and ortho from the pixel: the plane's normal (a, b), the line
            // D = (-b, a), the sample Q = (dV, q) and the eye O = (|P|, 0).
            float a = -dot(Ns, px.P) * px.invLen;
#if _SSILVB_EDGE_PLANE_LIGHT
            float b = dot(Ns, s.ortho), q = dot(smp.delta, s.ortho);
#else
            // The plane for AO alone: ortho's two dot products made again from the slice's screen direction d,
            // not held through the march: ortho is (P x d) x P = d |P|^2 - P (P . d) over its length
            // |P| sqrt(|d|^2 |P|^2 - (P . d)^2), taken in scalars (its vector held 4 registers more). d from dirUV,
            // which the march holds, scaled by the pixel's area; the max, a no-op on |dirUV| < 1, keeps the compiler
            // from reading dirUV times a constant as SSILVB_MakeSlice's cos and sin, which it then held. |P| as
            // |P|^2 / |P|: written 1 / invLen, the compiler took it as sqrt(|P|^2) and held |P|^2.
            float2 dirUV = max(s.dirUV, -1.0), d = float2(dirUV.x * prm.pixelSize.y, -dirUV.y * prm.pixelSize.x);
            float pp = 1.0 / (px.invLen * px.invLen), lenP = pp * px.invLen, pd = dot(px.P.xy, d);
            float k = rsqrt(max(pp * (dot(d, d) * pp - pd * pd), 1e-30));
            float b = (dot(Ns.xy, d) * pp + a * pd * lenP) * k;
            float q = (dot(smp.delta.xy, d) * pp + smp.dV * pd * lenP) * k;
#endif
            // Off screen is the far side of the line from the eye through Q from the pixel: D must cross it away
            // from P. (Its sign by ((dV - |P|) a + q b) q, taken over |P|: the cross product of Q - O and (-b, a).)
            // Where the line runs within a degree of the eye's ray through Q (a surface seen edge-on from the eye),
            // that sign is rounding, and which half of the line lies off screen is not known: skipped.
            float ex = smp.dV * px.invLen - 1.0, ey = q * px.invLen, cr = ex * a + ey * b;
#if _SSILVB_EDGE_PLANE_LIGHT
            [branch] if (cr * cr > SSILVB_EDGE_PLANE_MIN_SIN2 * (a * a + b * b) * (ex * ex + ey * ey))
#else
            // (The plane for AO alone keeps every line: its AO was as stable without the test, with a register less)
#endif
            {
                float2 D = cr * q > 0.0 ? float2(b, -a) : float2(-b, a);
#if _SSILVB_EDGE_PLANE_LIGHT
                // Light first: its newly lit sectors are those no sample occluded (without the mask of lit sectors).
                // Whether the line's points turn towards V from the sample's direction: the sign of Q x D.
                float light = SSILVB_VisibilityBeyond(vis, s, smp, prm, D, (smp.dV * D.y - q * D.x) * sgn < 0.0);
                gi += (w * light) * SSILVB_FetchRadiance(suv, SSILVB_RadianceLod(dist));
#endif
#if _SSILVB_EDGE_PLANE_AO
                // AO: the part of the line Q + t D, t >= 0, inside the AO radius's circle (|X|^2 = R^2 in the
                // slice plane), from where it enters (Q itself where Q is inside) to where it leaves. Only what lies
                // within the radius occludes AO, as the samples on screen do.
                float2 Q = float2(smp.dV, q), dn = D * rsqrt(max(dot(D, D), 1e-20));
                float qd = dot(Q, dn), disc = qd * qd - dot(Q, Q) + prm.radius2;
                float t1 = sqrt(max(disc, 0.0)) - qd;
                if (disc > 0.0 && t1 > 0.0)
                {
                    float t0 = max(-qd - sqrt(disc), 0.0);
                    SSILVB_VisibilityBeyondAO(vis, s, smp, prm, Q + t0 * dn, Q + t1 * dn, t0 > 0.0,
                                              !_SSILVB_EDGE_PLANE_LIGHT);
                }
#endif
            }
        }
    }
}
#endif

// One slice, both sides: from the pixel outwards, the AO radius's steps then the far steps out to the indirect
// radius (both in pixels), each sample read at the centre of its depth texel.
void SSILVB_MarchSlice(inout SSILVB_Visibility vis, inout float3 gi, inout float3 spec, inout SSILVB_Counts count,
                       inout float fetched, SSILVB_Slice s, SSILVB_Pixel px, SSILVB_Params prm, float2 uv,
                       SSILVB_Steps st, float w)
{
    int steps = prm.steps + prm.farSteps; // per side
    bool full = false;
    [loop] for (int side = 0; side < 2 && !full; side++)
    {
        float sgn = side == 0 ? 1.0 : -1.0;
        SSILVB_VisibilityBeginSide(vis, s, sgn);
#if _SSILVB_EDGE_PLANE_ON
        float2 edgeUV = 0.0; // where the side left the screen (SSILVB_EdgePlane), and the edge sample's distance
        float edgeDist = -1.0;
#endif
        [loop] for (int j = 0; j < steps; j++)
        {
            float dist = SSILVB_StepDistance(st, j, prm.power);
            float2 suv = uv + sgn * s.dirUV * dist;
            bool edge = false;
            if (any(suv < 0.0) || any(suv > 1.0))
            {
#if _SSILVB_OFFSCREEN_EDGE
                // Where this side leaves the screen (pixels from the pixel): off screen nothing further along it
                // is known, but the surface at the screen's edge is; one last sample there, in place of the ones
                // lost. (Where the last sample on screen was at the edge already, this one adds nothing new.)
                float2 d = sgn * s.dirUV;
                float2 border = d > 0.0 ? 1.0 - 0.5 * prm.pixelSize : 0.5 * prm.pixelSize;
                // Measured back from this sample, not out from the pixel: the same distance, and the pixel's own
                // coordinates (2 registers) need not stay live through the march.
                float2 toEdge = dist + (border - suv) / (abs(d) > 1e-12 ? d : 1e-12);
                count.off += float(steps - j - 1);
                dist = min(abs(d.x) > 1e-12 ? toEdge.x : 1e30, abs(d.y) > 1e-12 ? toEdge.y : 1e30);
                suv = uv + d * dist;
                edge = true;
#else
                count.off += float(steps - j);
                break; // off screen: nothing further along this side is known
#endif
            }
            // Coarser depth for far samples, read at the centre of its texel.
            float lod = SSILVB_DepthLod(dist);
#if _SSILVB_DEPTH_FILTER == 1
            suv = SSILVB_CentreTexel(suv, lod, prm.pixelSize);
            lod = 0.0;
#else
            suv = SSILVB_TexelCentre(suv, lod, prm.pixelSize);
#endif
#if _SSILVB_FETCH_ONLY
            SSILVB_FetchOnly(fetched, suv, lod, SSILVB_RadianceLod(dist));
#else
            SSILVB_Gather(vis, gi, spec, count, s, px, prm, suv, lod, dist, sgn, w);
#endif
#if _SSILVB_EDGE_PLANE_LIGHT && _SSILVB_EDGE_PLANE >= 2
            edgeUV = suv; // every sample: the side's last one, where the march ends, goes on as the edge's does
            edgeDist = dist;
#endif
            if (edge)
            {
#if _SSILVB_EDGE_PLANE_ON && !(_SSILVB_EDGE_PLANE_LIGHT && _SSILVB_EDGE_PLANE >= 2)
  #if _SSILVB_EDGE_PLANE_LIGHT
                edgeUV = suv;
  #endif
                edgeDist = dist;
#endif
                break; // the last sample of this side (the fetch-only twin's too)
            }
        }
#if _SSILVB_SKIP_FULLMASK && !_SSILVB_FETCH_ONLY
        // A full mask ends the slice: no later sample can change anything. Tested once per side, not per sample:
        // a slice fills within a side so rarely (at most a thousandth of the bench's samples were left) that the
        // test cost more than it saved (1 VALU per sample on RDNA2).
        if (SSILVB_VisibilityFull(vis))
        {
            full = true;
            count.full += side == 0 ? float(steps) : 0.0;
        }
#endif
#if _SSILVB_EDGE_PLANE_ON
        if (edgeDist >= 0.0 && !full)
        {
  #if !_SSILVB_EDGE_PLANE_LIGHT
            // The plane for AO alone: the edge sample's coordinates made again from its distance, not held
            // through the march
            edgeUV = uv + sgn * s.dirUV * edgeDist;
    #if _SSILVB_DEPTH_FILTER == 1
            edgeUV = SSILVB_CentreTexel(edgeUV, SSILVB_DepthLod(edgeDist), prm.pixelSize);
    #else
            edgeUV = SSILVB_TexelCentre(edgeUV, SSILVB_DepthLod(edgeDist), prm.pixelSize);
    #endif
  #endif
            SSILVB_EdgePlane(vis, gi, s, px, prm, edgeUV, edgeDist, sgn, w);
        }
#endif
    }
}

#if SSILVB_FEATURES >= 1
// Directional ambient of one slice: 4 sub-regions, each lit from its centre direction by its unoccluded share
// (amb), the same lookups unoccluded (open), and the GGX lobe's weight of the 4 directions (specNorm).
void SSILVB_SliceAmbient(SSILVB_Visibility vis, SSILVB_Slice s, SSILVB_Pixel px, float2 tanHalfFov, float alpha,
                         out float3 amb, out float3 open, out float specNorm)
{
    amb = 0.0;
    open = 0.0;
    specNorm = 0.0;
    // Both ways end at the function's end, not at a return from inside the branch: with that return, the compiler
    // held the last slice's results through every slice's march for the other way to keep (on RDNA2 6 to 9 registers
    // at default features, for SSILVB and HBIL alike).
#if SSILVB_FEATURES < 3
    // Ambient light the same from every direction (the default): the lookups cancel in amb / open, so the
    // sub-regions' centre directions are not needed, only their unoccluded shares. A uniform branch: every
    // pixel takes the same side, and the table lookups below are skipped.
    [branch] if (SSILVB_AmbientIsConstant())
    {
        open = SSILVB_AmbientConstant();
        float unset = 0.0;
        [unroll] for (int k = 0; k < 4; k++)
            unset += SSILVB_VisibilityUnset(vis, s, k);
        amb = 0.25 * unset * open;
    }
    else
#endif
    {
        SSILVB_AmbientSlice a = SSILVB_AmbientBegin(px.P, px.invLen, s.ortho, tanHalfFov);
        float4 cosT, sinT;
        SSILVB_FetchQuantiles(s.n, cosT, sinT);
        [unroll] for (int k = 0; k < 4; k++)
        {
            float3 Lk = SSILVB_AmbientAlong(a, cosT[k], sinT[k]);
            amb += SSILVB_VisibilityUnset(vis, s, k) * Lk;
            open += Lk;
#if SSILVB_FEATURES >= 3
            float3 wk = cosT[k] * px.V + sinT[k] * s.ortho;
            specNorm += SSILVB_GGX(saturate(dot(px.N, normalize(px.V + wk))), alpha);
#endif
        }
        amb *= 0.25;
        open *= 0.25;
        specNorm *= 0.25;
    }
}
#endif

SSILVB_Lighting SSILVB_IntegrateSlices(float2 uv, float2 pixel, float3 P, float3 N, SSILVB_Params prm)
{
    SSILVB_Lighting r = SSILVB_Unoccluded();
    SSILVB_Pixel px;
    px.P = P;
    px.N = N;
    px.invLen = rsqrt(dot(P, P));
#if !_SSILVB_GATHERS_LIGHT
    prm.giRadius = prm.radius; // no indirect light: nothing to gather beyond the AO radius
    prm.farSteps = 0;
#endif
    if (prm.giRadius <= prm.radius) // nothing beyond the AO radius
    {
        prm.giRadius = prm.radius;
        prm.farSteps = 0;
    }
    prm.continuityPx = prm.continuity / prm.focalPx;
#if _SSILVB_VISIBILITY == 0
    prm.cover = SSILVB_SectorCover(prm.steps);
#endif
    prm.radius2 = prm.radius * prm.radius; // once, not per sample: the compiler does not hoist them
    prm.giRadius2 = prm.giRadius * prm.giRadius;
    float radiusPx = prm.radius * prm.focalPx / P.z;
    float giRadiusPx = prm.giRadius * prm.focalPx / P.z;
#if _SSILVB_SKIP_TINY
    if (giRadiusPx < 1.0) // the search radius covers no other pixel: nothing can occlude
    {
        r.skips.y = 1.0;
        return r;
    }
#endif
    float2 noise = SSILVB_Noise(pixel, prm.frame);
    SSILVB_Steps st = SSILVB_MakeSteps(prm.steps, prm.farSteps, radiusPx, giRadiusPx, noise.y, prm.power);
    float wSum = 0.0, aoSum = 0.0;
    float3 giSum = 0.0, ambSum = 0.0, openSum = 0.0, specSum = 0.0;
    SSILVB_Counts count;
    count.rejected = 0.0; count.occlusionOnly = 0.0; count.contributing = 0.0; count.occupancy = 0.0;
    count.full = 0.0; count.off = 0.0;
    float fetched = 0.0; // the fetch-only twin's
    float alpha = max(prm.roughness * prm.roughness, 0.02);

    float normalScale = rsqrt(dot(px.N, px.N));
    [loop] for (int i = 0; i < prm.slices; i++)
    {
        float phi = (float(i) + noise.x) * SSILVB_PI / float(prm.slices);
        // The march holds neither the unit normal nor V: it reads the normal over the slice's projLen (px.N, one
        // multiply less per sample) and dot(delta, V) from P. Both are made again here, the normal unit again from
        // the last slice's (normalScale, 1 / |px.N|, made after its march). That is 4 registers fewer at the march's
        // peak, and on RDNA2 a wave per SIMD more for AO alone (SSILVB 40 VGPRs against 48, GTAO 40 either way).
        px.N *= normalScale;
        px.V = -px.P * px.invLen;
        SSILVB_Slice s = SSILVB_MakeSlice(phi, px.V, px.N, prm.pixelSize);
        px.N *= s.invProjLen;
#if _SSILVB_GATHERS_LIGHT
        float w = s.projLen * s.mass; // the march weighs each sample's light by the slice's weight
        wSum += w; // before the march: w alone is held through it (2 registers fewer than projLen and M)
#else
        float w = 0.0; // no light: the march does not need the slice's weight (made after it)
#endif
        float3 spec = 0.0;
        SSILVB_Visibility vis = SSILVB_VisibilityBegin(s);
        SSILVB_MarchSlice(vis, giSum, spec, count, fetched, s, px, prm, uv, st, w);
#if !_SSILVB_GATHERS_LIGHT
        // Without light the slice's weight is made after the march, from what the march holds anyway (its projLen
        // in the normal's length, and its mass in the representation's factors), not held through it: a register
        // fewer at the march's peak (on GCN, AO alone 36 VGPRs and 7 waves per SIMD where 40 and 6), for 4 VALU per
        // slice on RDNA2 (GTAO's 1). Not bit-identical: the weights move by their rounding (AO by under 5e-4).
        w = rsqrt(dot(px.N, px.N)) * SSILVB_VisibilityMass(vis, s); // 1 / |N / projLen| is projLen, to a rounding
        wSum += w;
#endif
        float sliceAO = SSILVB_VisibilityAO(vis, s);
        count.occupancy += 1.0 - sliceAO;
        aoSum += w * sliceAO;
#if SSILVB_FEATURES >= 1
        float3 amb, open;
        float specNorm;
        SSILVB_Pixel pxa = px;
        pxa.N = px.N * s.projLen; // unit again (the rough specular's lobe)
        SSILVB_SliceAmbient(vis, s, pxa, prm.tanHalfFov, alpha, amb, open, specNorm);
        ambSum += w * amb;
        openSum += w * open;
  #if SSILVB_FEATURES >= 3
        specSum += w * spec / max(specNorm, 1e-6);
  #endif
#endif
        normalScale = rsqrt(dot(px.N, px.N)); // the next slice's (made last: nothing above holds it)
    }

#if _SSILVB_FETCH_ONLY
    r.ao = frac(fetched); // keeps the fetches alive
#else
    float rw = wSum > 0.0 ? 1.0 / wSum : 0.0;
    r.ao = wSum > 0.0 ? aoSum * rw : 1.0;
    r.indirect = giSum * rw;
  #if SSILVB_FEATURES >= 1
    r.ambient = ambSum * rw;
    r.ambientOpen = openSum * rw;
  #endif
    r.specular = specSum * rw;
    float n = max(float(prm.slices * (prm.steps + prm.farSteps) * 2), 1.0);
    r.debug = float4(count.rejected / n, count.occlusionOnly / n, count.contributing / n,
                     count.occupancy / max(float(prm.slices), 1.0));
    r.skips = float4(0.0, 0.0, count.full / n, count.off / n);
#endif
    return r;
}

#endif // _SSILVB_SLICES_FXH

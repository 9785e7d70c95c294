// SSILVB/Normals.fxh: view-space normals reconstructed from depth alone (ReShade gives no normals).
//
// cross(ddx(P), ddy(P)) mixes foreground and background at every silhouette. Instead, per screen axis, take
// the side whose two taps extrapolate best to the centre pixel (Yuwen Wu, "Accurate Normal Reconstruction
// from Depth Buffer", atyuwen.github.io/posts/normal-reconstruction, 2022). The extrapolation is done on
// 1/z, which is affine in screen space on a plane, so planes at any angle choose a side with zero error.
#ifndef _SSILVB_NORMALS_FXH
#define _SSILVB_NORMALS_FXH

// Relative 1/z extrapolation error above which a side is taken to cross a depth edge.
static const float SSILVB_NORMAL_EDGE_ERROR = 0.002;
// Below this error a side's two taps lie on one smooth surface: above the extrapolation error of curved
// surfaces near their rim, below that of depth edges (tests/shaders/test_depth_normals.py holds the
// resulting normals to 1 degree on analytic spheres, planes and creases).
static const float SSILVB_NORMAL_SMOOTH_ERROR = 0.05;

// Relative error of predicting 1/z at the centre from the taps one and two pixels away on one side.
// A tap with z <= 0 lies outside the screen: that side is unusable.
float SSILVB_SideError(float zCenter, float z1, float z2)
{
    if (z1 <= 0.0 || z2 <= 0.0)
        return 1e30;
    return abs((2.0 / z1 - 1.0 / z2) * zCenter - 1.0);
}

// Tangent along one screen axis from the centre `c` and the taps on its negative (n1, n2) and positive
// (p1, p2) sides. Where both sides continue the surface, the central difference is second-order accurate
// on curved surfaces; where one side extrapolates much worse than the other, it crosses a depth edge and
// the better side alone is used, with the second-order three-point difference when its own two taps agree.
// (On a curved surface both sides err alike; at an edge one side errs alone.)
float3 SSILVB_Tangent(float3 c, float3 n1, float3 n2, float3 p1, float3 p2)
{
    float eN = SSILVB_SideError(c.z, n1.z, n2.z);
    float eP = SSILVB_SideError(c.z, p1.z, p2.z);
    if (max(eN, eP) < max(SSILVB_NORMAL_EDGE_ERROR, 4.0 * min(eN, eP)))
        return (p1 - n1) * 0.5;
    if (eN < eP)
        return eN < SSILVB_NORMAL_SMOOTH_ERROR ? (3.0 * c - 4.0 * n1 + n2) * 0.5 : c - n1;
    return eP < SSILVB_NORMAL_SMOOTH_ERROR ? (4.0 * p1 - p2 - 3.0 * c) * 0.5 : p1 - c;
}

// Normal at view-space position `c` from the positions one (l1, r1, u1, d1) and two (l2, ...) pixels
// left, right, up and down. Faces the camera; never NaN (falls back to the view direction).
float3 SSILVB_NormalFromTaps(float3 c, float3 l1, float3 l2, float3 r1, float3 r2,
                             float3 u1, float3 u2, float3 d1, float3 d2)
{
    float3 dx = SSILVB_Tangent(c, l1, l2, r1, r2); // points right
    float3 dy = SSILVB_Tangent(c, u1, u2, d1, d2); // points down the screen
    float3 n = cross(dx, dy);                      // for a plane facing the camera, n.z < 0
    float len2 = dot(n, n);
    float3 toEye = -c * rsqrt(max(dot(c, c), 1e-30));
    if (!(len2 > 1e-30) || !(len2 < 1e30)) // also catches NaN
        return toEye;
    n *= rsqrt(len2);
    return dot(n, toEye) < 0.0 ? -n : n;
}

#endif // _SSILVB_NORMALS_FXH

// SSILVB/Normals.fxh: view-space normals reconstructed from depth alone (ReShade gives no normals).
//
// cross(ddx(P), ddy(P)) mixes foreground and background at every silhouette. Instead, per screen axis, take
// the side whose two taps extrapolate best to the centre pixel (Yuwen Wu, "Accurate Normal Reconstruction
// from Depth Buffer", atyuwen.github.io/posts/normal-reconstruction, 2022). The extrapolation is done on
// 1/z, which is affine in screen space on a plane, so planes at any angle choose a side with zero error.
//
// Version history
//   1  first version.
#ifndef SSILVB_NORMALS_FXH
#define SSILVB_NORMALS_FXH
#define SSILVB_NORMALS_VERSION 1

// Relative error of predicting 1/z at the centre from the taps one and two pixels away on one side.
// A tap with z <= 0 lies outside the screen: that side is unusable.
float SSILVB_SideError(float zCenter, float z1, float z2)
{
    if (z1 <= 0.0 || z2 <= 0.0)
        return 1e30;
    return abs((2.0 / z1 - 1.0 / z2) * zCenter - 1.0);
}

// Normal at view-space position `c` from the positions one (l1, r1, u1, d1) and two (l2, ...) pixels
// left, right, up and down. Faces the camera; never NaN (falls back to the view direction).
float3 SSILVB_NormalFromTaps(float3 c, float3 l1, float3 l2, float3 r1, float3 r2,
                             float3 u1, float3 u2, float3 d1, float3 d2)
{
    float3 dx = SSILVB_SideError(c.z, l1.z, l2.z) < SSILVB_SideError(c.z, r1.z, r2.z) ? c - l1 : r1 - c;
    float3 dy = SSILVB_SideError(c.z, u1.z, u2.z) < SSILVB_SideError(c.z, d1.z, d2.z) ? c - u1 : d1 - c;
    float3 n = cross(dx, dy); // dx points right and dy down the screen: for a facing plane, n.z < 0
    float len2 = dot(n, n);
    float3 toEye = -c * rsqrt(max(dot(c, c), 1e-30));
    if (!(len2 > 1e-30) || !(len2 < 1e30)) // also catches NaN
        return toEye;
    n *= rsqrt(len2);
    return dot(n, toEye) < 0.0 ? -n : n;
}

#endif // SSILVB_NORMALS_FXH

#pragma once
/// @file camera.h
/// A camera defined like vtkCamera, so that a VTK camera with the same position,
/// focal point, view-up, view angle (or parallel scale) and window size shows
/// the same view. See docs/rendering.md for the mapping.
///
/// Pixel coordinates: (px, py) with px in [0, width] to the right and py in
/// [0, height] downwards from the top row (PNG order); pixel (i, j) covers
/// [i, i+1] x [j, j+1] and its ray goes through the centre (i+0.5, j+0.5).
/// VTK's display y runs upwards from the bottom: display y = height - py.

#include <string>

#include "wavamr/render/geometry.h"

namespace wavamr {

enum class Projection {
    Perspective,   ///< vtkCamera default
    Orthographic,  ///< vtkCamera::ParallelProjectionOn
};
/// "perspective" or "orthographic" (also "parallel", "ortho"). @throws InputError.
Projection parseProjection(const std::string& s);
const char* projectionName(Projection p);

/// Camera state, with vtkCamera's defaults.
struct Camera {
    Vec3 position{0, 0, 1};    ///< eye (perspective); orthographic rays are parallel to focalPoint - position
    Vec3 focalPoint{0, 0, 0};  ///< point the camera looks at
    Vec3 viewUp{0, 1, 0};      ///< up direction (orthogonalised when rays are made)
    double viewAngle = 30.0;   ///< vertical view angle in degrees (perspective). Default 30.
    double parallelScale = 1.0;  ///< half the view height in world units (orthographic). Default 1.
    Projection projection = Projection::Perspective;  ///< Default perspective.
    int width = 500, height = 500;  ///< image size in pixels. Default 500x500.
};

/// vtkRenderer::ResetCamera(bounds): keeps the viewing direction, puts the
/// focal point at the box centre and backs off until the bounding sphere (radius
/// half the diagonal) fits the view angle; parallel scale = that radius (divided
/// by the aspect width/height when it is below 1).
void resetCamera(Camera& camera, const WorldBox& bounds);
/// vtkCamera::Azimuth: rotates the position about the view-up through the focal point.
void azimuth(Camera& camera, double degrees);
/// vtkCamera::Elevation: rotates the position about the camera's right axis
/// (negated) through the focal point; the view-up is left as it was.
void elevation(Camera& camera, double degrees);
/// vtkCamera::OrthogonalizeViewUp: view-up made perpendicular to the view direction.
void orthogonalizeViewUp(Camera& camera);
/// vtkCamera::Zoom: view angle (perspective) or parallel scale (orthographic) divided by @p factor.
/// @pre factor > 0.
void zoom(Camera& camera, double factor);

/// Options of cameraForBounds().
struct ViewOptions {
    Projection projection = Projection::Perspective;  ///< Default perspective.
    double azimuth = 0.0;    ///< degrees. Default 0.
    double elevation = 0.0;  ///< degrees. Default 0.
    double zoom = 1.0;       ///< > 0. Default 1.
    double viewAngle = 30.0; ///< degrees, in (0, 180). Default 30.
    int width = 500, height = 500;  ///< Default 500x500.
};

/// The view wavamr render uses: vtkCamera defaults (looking down -z, y up),
/// ResetCamera(bounds), Azimuth, Elevation, OrthogonalizeViewUp, Zoom, in that order.
Camera cameraForBounds(const WorldBox& bounds, const ViewOptions& options);

/// The orthonormal frame of the camera: right, up and the direction of projection.
struct CameraFrame {
    Vec3 right, up, forward;
};
CameraFrame cameraFrame(const Camera& camera);

/// Primary ray through pixel coordinates (px, py); unit direction. For a
/// perspective camera it starts at the eye, for an orthographic one on the
/// plane through the position perpendicular to the view direction.
Ray primaryRay(const Camera& camera, const CameraFrame& frame, double px, double py);

/// World size of one pixel at distance @p t along a primary ray: constant for
/// orthographic cameras, proportional to t for perspective ones.
/// @param[out] base, perDistance footprint(t) = base + perDistance * t.
void pixelFootprint(const Camera& camera, double& base, double& perDistance);

}  // namespace wavamr

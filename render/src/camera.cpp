#include "wavamr/render/camera.h"

#include <cmath>

#include "wavamr/error.h"

namespace wavamr {

namespace {
constexpr double kDegree = M_PI / 180.0;

/// Rotation of v by @p degrees about the unit-normalised @p axis (right-handed,
/// as vtkTransform::RotateWXYZ).
Vec3 rotate(Vec3 v, Vec3 axis, double degrees) {
    const Vec3 a = normalized(axis);
    const double c = std::cos(degrees * kDegree), s = std::sin(degrees * kDegree);
    return c * v + s * cross(a, v) + ((1 - c) * dot(a, v)) * a;
}
}  // namespace

Projection parseProjection(const std::string& s) {
    if (s == "perspective") return Projection::Perspective;
    if (s == "orthographic" || s == "parallel" || s == "ortho") return Projection::Orthographic;
    throw InputError("--projection: '" + s + "' is not perspective or orthographic");
}

const char* projectionName(Projection p) { return p == Projection::Perspective ? "perspective" : "orthographic"; }

CameraFrame cameraFrame(const Camera& camera) {
    // As vtkPerspectiveTransform::SetupCamera: the view-plane normal points from
    // the focal point to the eye; sideways = up x normal; up = normal x sideways.
    const Vec3 normal = normalized(camera.position - camera.focalPoint);
    const Vec3 right = normalized(cross(camera.viewUp, normal));
    const Vec3 up = cross(normal, right);
    return {right, up, -1.0 * normal};
}

void resetCamera(Camera& camera, const WorldBox& bounds) {
    const Vec3 centre = bounds.centre();
    const Vec3 w = bounds.size();
    double radius = dot(w, w);
    if (radius == 0) radius = 1.0;
    radius = std::sqrt(radius) * 0.5;
    double angle = camera.viewAngle * kDegree;
    double parallelScale = radius;
    const double aspect = double(camera.width) / double(camera.height);
    if (aspect < 1.0) {
        // Tall window: VTK's vertical angle is the smaller one.
        angle = 2.0 * std::atan(std::tan(angle * 0.5) * aspect);
        parallelScale /= aspect;
    }
    const double distance = radius / std::sin(angle * 0.5);
    Vec3 normal = normalized(camera.position - camera.focalPoint);
    if (std::abs(dot(normalized(camera.viewUp), normal)) > 0.999)
        camera.viewUp = {-camera.viewUp.z, camera.viewUp.x, camera.viewUp.y};
    camera.focalPoint = centre;
    camera.position = centre + distance * normal;
    camera.parallelScale = parallelScale;
}

void azimuth(Camera& camera, double degrees) {
    camera.position = camera.focalPoint + rotate(camera.position - camera.focalPoint, camera.viewUp, degrees);
}

void elevation(Camera& camera, double degrees) {
    const Vec3 axis = -1.0 * cameraFrame(camera).right;
    camera.position = camera.focalPoint + rotate(camera.position - camera.focalPoint, axis, degrees);
}

void orthogonalizeViewUp(Camera& camera) { camera.viewUp = cameraFrame(camera).up; }

void zoom(Camera& camera, double factor) {
    if (!(factor > 0)) throw InputError("zoom factor must be positive");
    if (camera.projection == Projection::Perspective) camera.viewAngle /= factor;
    else camera.parallelScale /= factor;
}

Camera cameraForBounds(const WorldBox& bounds, const ViewOptions& o) {
    if (o.width < 1 || o.height < 1) throw InputError("image size must be at least 1x1");
    if (!(o.viewAngle > 0 && o.viewAngle < 180)) throw InputError("--view-angle must be in (0, 180) degrees");
    if (!(o.zoom > 0) || !std::isfinite(o.zoom)) throw InputError("--zoom must be a positive number");
    if (!std::isfinite(o.azimuth) || !std::isfinite(o.elevation)) throw InputError("--azimuth/--elevation must be finite");
    Camera c;
    c.viewAngle = o.viewAngle;
    c.projection = o.projection;
    c.width = o.width;
    c.height = o.height;
    resetCamera(c, bounds);
    azimuth(c, o.azimuth);
    elevation(c, o.elevation);
    orthogonalizeViewUp(c);
    zoom(c, o.zoom);
    return c;
}

Ray primaryRay(const Camera& camera, const CameraFrame& f, double px, double py) {
    const double aspect = double(camera.width) / double(camera.height);
    const double nx = 2.0 * px / camera.width - 1.0;   // NDC, -1 at the left edge
    const double ny = 1.0 - 2.0 * py / camera.height;  // NDC, +1 at the top edge
    Ray r;
    if (camera.projection == Projection::Perspective) {
        const double h = std::tan(0.5 * camera.viewAngle * kDegree);
        r.origin = camera.position;
        r.direction = normalized(f.forward + (nx * h * aspect) * f.right + (ny * h) * f.up);
    } else {
        const double h = camera.parallelScale;
        r.origin = camera.position + (nx * h * aspect) * f.right + (ny * h) * f.up;
        r.direction = f.forward;
    }
    return r;
}

void pixelFootprint(const Camera& camera, double& base, double& perDistance) {
    if (camera.projection == Projection::Perspective) {
        base = 0.0;
        perDistance = 2.0 * std::tan(0.5 * camera.viewAngle * kDegree) / camera.height;
    } else {
        base = 2.0 * camera.parallelScale / camera.height;
        perDistance = 0.0;
    }
}

}  // namespace wavamr

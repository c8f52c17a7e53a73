#include <gtest/gtest.h>

#include "wavamr/error.h"
#include "wavamr/render/camera.h"

using namespace wavamr;

namespace {
double angleBetween(Vec3 a, Vec3 b) { return std::acos(std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0)) * 180 / M_PI; }
void expectNear(Vec3 a, Vec3 b, double tol) {
    EXPECT_NEAR(a.x, b.x, tol);
    EXPECT_NEAR(a.y, b.y, tol);
    EXPECT_NEAR(a.z, b.z, tol);
}
}  // namespace

// ResetCamera: the focal point is the box centre, the eye on the view-plane
// normal (+z for the default camera) at the distance where the bounding
// sphere touches the view cone: distance * sin(angle / 2) = radius.
TEST(Camera, ResetCameraFitsTheBoundingSphereInTheViewAngle) {
    const WorldBox box{{0, 0, 0}, {10, 20, 5}};
    for (auto [w, h] : {std::pair{400, 300}, std::pair{300, 400}}) {
        Camera c;
        c.width = w;
        c.height = h;
        resetCamera(c, box);
        const double radius = 0.5 * std::sqrt(100 + 400 + 25);
        expectNear(c.focalPoint, {5, 10, 2.5}, 1e-12);
        EXPECT_NEAR(c.position.x, 5, 1e-12);
        EXPECT_NEAR(c.position.y, 10, 1e-12);
        const double d = c.position.z - 2.5;
        const double aspect = double(w) / h;
        // The smaller of the two view angles (vertical unless the window is tall).
        const double half = aspect >= 1 ? 15 * M_PI / 180 : std::atan(std::tan(15 * M_PI / 180) * aspect);
        EXPECT_NEAR(d * std::sin(half), radius, 1e-9);
        EXPECT_NEAR(c.parallelScale, aspect >= 1 ? radius : radius / aspect, 1e-12);
    }
}

// Azimuth rotates about the view-up through the focal point, right-handed:
// +90 degrees takes an eye on +z to +x. Elevation +90 takes it to +y.
TEST(Camera, AzimuthAndElevationRotateAboutTheFocalPoint) {
    Camera c;
    c.position = {1, 2, 13};
    c.focalPoint = {1, 2, 3};
    azimuth(c, 90);
    expectNear(c.position, {11, 2, 3}, 1e-12);
    Camera e;
    e.position = {1, 2, 13};
    e.focalPoint = {1, 2, 3};
    elevation(e, 30);
    expectNear(e.position, {1, 2 + 10 * std::sin(M_PI / 6), 3 + 10 * std::cos(M_PI / 6)}, 1e-12);
    expectNear(e.viewUp, {0, 1, 0}, 0);  // Elevation keeps the view-up (as VTK)
    orthogonalizeViewUp(e);
    EXPECT_NEAR(dot(e.viewUp, normalized(e.position - e.focalPoint)), 0, 1e-12);
    EXPECT_NEAR(norm(e.viewUp), 1, 1e-12);
    Camera r = c;
    azimuth(r, 360);
    expectNear(r.position, c.position, 1e-12);
}

TEST(Camera, ZoomDividesTheViewAngleOrTheParallelScale) {
    Camera c;
    zoom(c, 2);
    EXPECT_DOUBLE_EQ(c.viewAngle, 15);
    c.projection = Projection::Orthographic;
    c.parallelScale = 3;
    zoom(c, 1.5);
    EXPECT_DOUBLE_EQ(c.parallelScale, 2);
    EXPECT_THROW(zoom(c, 0), InputError);
}

// Primary rays: the centre ray hits the focal point; a ray through the middle
// of the top edge is half the view angle off the axis (perspective) or the
// parallel scale above it (orthographic); the right edge, aspect times that.
TEST(Camera, PrimaryRaysSpanTheViewAngleOrTheParallelScale) {
    const WorldBox box{{-1, -2, -3}, {4, 5, 6}};
    for (Projection p : {Projection::Perspective, Projection::Orthographic}) {
        ViewOptions v;
        v.projection = p;
        v.azimuth = 25;
        v.elevation = -35;
        v.zoom = 1.7;
        v.width = 300;
        v.height = 200;
        const Camera c = cameraForBounds(box, v);
        const CameraFrame f = cameraFrame(c);
        EXPECT_NEAR(dot(f.right, f.up), 0, 1e-12);
        EXPECT_NEAR(dot(f.right, f.forward), 0, 1e-12);
        expectNear(cross(f.right, f.up), -1.0 * f.forward, 1e-12);  // right-handed: right x up = towards the eye
        const Ray centre = primaryRay(c, f, 150, 100);
        const Vec3 toFocal = c.focalPoint - centre.origin;
        EXPECT_NEAR(norm(cross(toFocal, centre.direction)), 0, 1e-9);
        const Ray top = primaryRay(c, f, 150, 0), right = primaryRay(c, f, 300, 100);
        if (p == Projection::Perspective) {
            EXPECT_NEAR(angleBetween(top.direction, f.forward), c.viewAngle / 2, 1e-9);
            EXPECT_GT(dot(top.direction, f.up), 0);  // py = 0 is the top row
            EXPECT_NEAR(std::tan(angleBetween(right.direction, f.forward) * M_PI / 180),
                        1.5 * std::tan(c.viewAngle / 2 * M_PI / 180), 1e-9);
            EXPECT_NEAR(c.viewAngle, 30 / 1.7, 1e-12);
        } else {
            EXPECT_NEAR(dot(top.origin - centre.origin, f.up), c.parallelScale, 1e-9);
            EXPECT_NEAR(dot(right.origin - centre.origin, f.right), 1.5 * c.parallelScale, 1e-9);
            expectNear(top.direction, f.forward, 1e-15);
        }
    }
}

TEST(Camera, BadViewsAreInputErrors) {
    const WorldBox box{{0, 0, 0}, {1, 1, 1}};
    ViewOptions v;
    v.width = 0;
    EXPECT_THROW(cameraForBounds(box, v), InputError);
    v = {};
    v.viewAngle = 180;
    EXPECT_THROW(cameraForBounds(box, v), InputError);
    v = {};
    v.zoom = -1;
    EXPECT_THROW(cameraForBounds(box, v), InputError);
    EXPECT_THROW(parseProjection("fisheye"), InputError);
    EXPECT_EQ(parseProjection("orthographic"), Projection::Orthographic);
}

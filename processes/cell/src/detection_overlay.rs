//! `cell detect --overlay`: the detection drawn on the image it came from, the
//! crop as a yellow frame and each candidate as a dot with its gripper axes
//! (x closing red, y green, z approach blue, 5 cm each) projected into the image.

use cell_contract::CameraIntrinsics;
use grasp_detection::Detection;
use image::{Rgb, RgbImage};
use nalgebra::{Point3, Vector3};

const AXIS_M: f64 = 0.05;
const YELLOW: Rgb<u8> = Rgb([255, 220, 0]);
const AXIS_COLOURS: [Rgb<u8>; 3] = [Rgb([230, 30, 30]), Rgb([30, 200, 30]), Rgb([40, 90, 255])];

pub fn draw(image: &mut RgbImage, detection: &Detection<'_>, k: &CameraIntrinsics) {
    let c = detection.crop;
    let (x0, y0, x1, y1) = (c.x0 as f64, c.y0 as f64, c.x1 as f64 - 1.0, c.y1 as f64 - 1.0);
    for (a, b) in [((x0, y0), (x1, y0)), ((x1, y0), (x1, y1)), ((x1, y1), (x0, y1)), ((x0, y1), (x0, y0))] {
        line(image, a, b, YELLOW, 2);
    }
    let project = |p: &Point3<f64>| (p.z > 0.0).then(|| (k.fx * p.x / p.z + k.cx, k.fy * p.y / p.z + k.cy));
    for candidate in detection.candidates.iter().rev() {
        let pose = &candidate.camera_from_grasp;
        let origin = Point3::from(pose.translation.vector);
        let Some(o) = project(&origin) else { continue };
        for (axis, colour) in [Vector3::x(), Vector3::y(), Vector3::z()].into_iter().zip(AXIS_COLOURS) {
            if let Some(end) = project(&(origin + pose.rotation * axis * AXIS_M)) {
                line(image, o, end, colour, 2);
            }
        }
        disc(image, candidate.image.pixel, 6, YELLOW);
    }
}

/// A line `width` pixels wide, clipped to the image.
fn line(image: &mut RgbImage, (xa, ya): (f64, f64), (xb, yb): (f64, f64), colour: Rgb<u8>, width: i64) {
    let steps = (xb - xa).abs().max((yb - ya).abs()).ceil().clamp(1.0, 20_000.0) as usize;
    for i in 0..=steps {
        let t = i as f64 / steps as f64;
        let (x, y) = (xa + t * (xb - xa), ya + t * (yb - ya));
        for dy in 0..width {
            for dx in 0..width {
                put(image, x.round() as i64 + dx - width / 2, y.round() as i64 + dy - width / 2, colour);
            }
        }
    }
}

fn disc(image: &mut RgbImage, centre: [f64; 2], radius: i64, colour: Rgb<u8>) {
    let (cx, cy) = (centre[0].round() as i64, centre[1].round() as i64);
    for dy in -radius..=radius {
        for dx in -radius..=radius {
            if dx * dx + dy * dy <= radius * radius {
                put(image, cx + dx, cy + dy, colour);
            }
        }
    }
}

fn put(image: &mut RgbImage, x: i64, y: i64, colour: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < image.width() && (y as u32) < image.height() {
        image.put_pixel(x as u32, y as u32, colour);
    }
}

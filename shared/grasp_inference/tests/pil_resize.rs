//! The preprocessing resize against PIL's (`Image.resize(..., BILINEAR)`, as the
//! training package resizes) on the real 2208 x 1242 sample image: byte for byte.

mod common;

use common::{fixture, load_png, real_image_path, reference, usizes};
use grasp_inference::{pil_bilinear_resize, CropRect, RgbImage};

fn fnv1a64(data: &[u8]) -> String {
    let mut h: u64 = 0xcbf29ce484222325;
    for &b in data {
        h = (h ^ b as u64).wrapping_mul(0x100000001b3);
    }
    format!("{h:016x}")
}

fn hex(bytes: &str) -> Vec<u8> {
    (0..bytes.len()).step_by(2).map(|i| u8::from_str_radix(&bytes[i..i + 2], 16).unwrap()).collect()
}

#[test]
fn resize_matches_pil_exactly_on_the_real_image() {
    let path = real_image_path();
    assert!(path.is_file(), "{}: the shared sample image is missing (shared/data of the checkout)", path.display());
    let (w, h, data) = load_png(&path);
    let image = RgbImage::new(w, h, &data).unwrap();
    for case in reference()["pil_resize"].as_array().unwrap() {
        let name = case["name"].as_str().unwrap();
        let c = usizes(&case["crop"]);
        let crop = CropRect::new(c[0], c[1], c[2], c[3]);
        let size = usizes(&case["size"]);
        let (oh, ow) = (size[0], size[1]);
        let ours = pil_bilinear_resize(&image, crop, ow, oh);
        if let Some(png) = case["png"].as_str() {
            let (pw, ph, pil) = load_png(&fixture(png));
            assert_eq!((pw, ph), (ow, oh), "{name}");
            let max = ours.iter().zip(&pil).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
            assert_eq!(max, 0, "{name}: max difference to PIL {max}");
        } else {
            for (row, bytes) in case["rows_hex"].as_object().unwrap() {
                let r: usize = row.parse().unwrap();
                let pil = hex(bytes.as_str().unwrap());
                let max = ours[r * ow * 3..(r + 1) * ow * 3].iter().zip(&pil).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
                assert_eq!(max, 0, "{name}: row {r} differs from PIL by up to {max}");
            }
            assert_eq!(fnv1a64(&ours), case["fnv1a64"].as_str().unwrap(), "{name}: checksum of the whole image");
        }
    }
}

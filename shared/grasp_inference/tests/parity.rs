//! The whole chain against the Python reference of `make_fixtures.py` (PIL resize,
//! normalisation, onnxruntime, `cedirnet.peaks.find_peaks`, atan2, the crop mapping):
//! same peaks, confidences, angles and image positions.

mod common;

use common::{fixture, floats, load_png, reference, runtime, usizes};
use grasp_inference::{CropRect, GraspPipeline, PipelineOptions, RgbImage, Variant};
use serde_json::Value;

fn case(name: &str) -> &'static Value {
    reference()["cases"].as_array().unwrap().iter().find(|c| c["name"] == name).unwrap()
}

fn crop_of(case: &Value) -> CropRect {
    let c = usizes(&case["crop"]);
    CropRect::new(c[0], c[1], c[2], c[3])
}

fn pipeline(case: &Value) -> GraspPipeline {
    let dense = fixture(case["dense"].as_str().unwrap());
    let locnet = fixture(case["locnet"].as_str().unwrap());
    let options = PipelineOptions { image_size: Some((240, 180)), ..Default::default() };
    GraspPipeline::load(&runtime(), &dense, &locnet, &options).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `case` on `model` and compares everything with the reference.
fn check(model: &mut GraspPipeline, case: &Value) {
    let name = case["name"].as_str().unwrap();
    let (w, h, rgb) = load_png(&fixture(case["image"].as_str().unwrap()));
    let image = RgbImage::new(w, h, &rgb).unwrap();
    let d = model.run(&image, crop_of(case)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let expected = case["candidates"].as_array().unwrap();
    assert_eq!(d.peaks_total as u64, case["peaks_total"].as_u64().unwrap(), "{name}: number of peaks");
    assert_eq!(d.candidates.len(), expected.len(), "{name}: {:#?}", d.candidates);
    assert!(d.dropped.is_empty() && d.nan_direction_pixels == 0 && d.nan_heat_pixels == 0);
    for (i, (got, want)) in d.candidates.iter().zip(expected).enumerate() {
        let heat_pixel = usizes(&want["locnet_pixel"]);
        assert_eq!(got.heat_pixel.to_vec(), heat_pixel, "{name} #{i}: peak position");
        let conf = want["confidence"].as_f64().unwrap();
        assert!((got.confidence as f64 - conf).abs() < 1e-5, "{name} #{i}: confidence {} vs {conf}", got.confidence);
        for (a, b) in got.model_pixel.iter().zip(floats(&want["model_pixel"])) {
            assert!((a - b).abs() < 0.5, "{name} #{i}: model pixel {:?}", got.model_pixel);
        }
        for (a, b) in got.pixel.iter().zip(floats(&want["pixel"])) {
            assert!((a - b).abs() < 1e-6, "{name} #{i}: image pixel {:?} vs {:?}", got.pixel, want["pixel"]);
        }
        for (axis, (a, b)) in got.euler.iter().zip(floats(&want["euler"])).enumerate() {
            assert!((a - b).abs() < 1e-4, "{name} #{i}: angle {axis}: {a} vs {b}");
        }
        assert_eq!(got.yaw_only, case["variant"] == "3dof");
    }
    let sum: f64 = model.fields().iter().map(|v| v.abs() as f64).sum();
    let want = case["fields_abs_sum"].as_f64().unwrap();
    assert!((sum - want).abs() / want < 1e-5, "{name}: sum |fields| {sum} vs {want}");
}

#[test]
fn six_dof_with_a_dynamic_locnet_matches_python_frame_after_frame() {
    let first = case("6dof_dynamic_locnet");
    let mut model = pipeline(first);
    assert_eq!(model.dense_card().variant, Variant::SixDof);
    assert_eq!(model.locnet_input_size(), (64, 48), "a dynamic LocNet runs at the dense size");
    check(&mut model, first);

    // The preprocessed input, bit for bit (PIL resize and the same f32 operations).
    let bytes = std::fs::read(fixture("input_6dof.f32")).unwrap();
    let python: Vec<f32> = bytes.chunks_exact(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    assert_eq!(model.input_tensor(), &python[..]);

    // Another crop (enlarged this time) through the same buffers and bindings, then the
    // first again: nothing stays from an earlier frame.
    check(&mut model, case("6dof_upscaled_crop"));
    check(&mut model, first);
}

#[test]
fn three_dof_with_a_fixed_size_locnet_matches_python() {
    let c = case("3dof_fixed_locnet");
    let mut model = pipeline(c);
    assert_eq!(model.dense_card().variant, Variant::ThreeDof);
    assert_eq!(model.locnet_input_size(), (32, 32), "a fixed LocNet gets the resized field");
    check(&mut model, c);
}

#[test]
fn candidates_are_where_the_direction_field_converges() {
    // The stand-in's field points at GRASP_POINTS (model pixels); LocNet must find
    // them and the crop mapping must put them at the right image pixels.
    let c = case("6dof_dynamic_locnet");
    let mut model = pipeline(c);
    let (w, h, rgb) = load_png(&fixture("image.png"));
    let crop = crop_of(c);
    let d = model.run(&RgbImage::new(w, h, &rgb).unwrap(), crop).unwrap();
    let size = usizes(&reference()["model_size"]);
    let (mh, mw) = (size[0] as f64, size[1] as f64);
    for point in reference()["grasp_points_model_px"].as_array().unwrap() {
        let p = floats(point);
        let near = d.candidates.iter().take(3).find(|g| (g.model_pixel[0] - p[0]).hypot(g.model_pixel[1] - p[1]) < 2.0);
        let g = near.unwrap_or_else(|| panic!("no candidate near {p:?}: {:#?}", d.candidates));
        let u = crop.x0 as f64 + g.model_pixel[0] * crop.width() as f64 / mw;
        let v = crop.y0 as f64 + g.model_pixel[1] * crop.height() as f64 / mh;
        assert!((g.pixel[0] - u).abs() < 1e-9 && (g.pixel[1] - v).abs() < 1e-9, "{:?} vs {:?}", g.pixel, [u, v]);
    }
    let t = d.timings;
    assert!(t.dense > std::time::Duration::ZERO && t.locnet > std::time::Duration::ZERO);
}

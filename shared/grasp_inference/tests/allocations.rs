//! After the first frame, preprocessing, LocNet's input, peaks and decoding allocate
//! nothing (a counting global allocator, this thread only). The two ONNX Runtime
//! calls are counted and printed, not asserted: `ort` allocates a little per run
//! (the input binding's name, the output list), ONNX Runtime's own C++ allocations
//! do not go through Rust's allocator at all.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use common::{fixture, load_png, runtime};
use grasp_inference::{CropRect, GraspPipeline, PipelineOptions, RgbImage};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn bump() {
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        bump();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        bump();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations(f: impl FnOnce()) -> usize {
    let before = ALLOCATIONS.with(Cell::get);
    f();
    ALLOCATIONS.with(Cell::get) - before
}

#[test]
fn a_second_frame_allocates_nothing_outside_onnx_runtime() {
    let (w, h, rgb) = load_png(&fixture("image.png"));
    let image = RgbImage::new(w, h, &rgb).unwrap();
    for (dense, locnet) in [("dense_6dof.onnx", "locnet.onnx"), ("dense_3dof.onnx", "locnet_fixed32.onnx")] {
        let options = PipelineOptions { image_size: Some((w, h)), ..Default::default() };
        let mut model = GraspPipeline::load(&runtime(), &fixture(dense), &fixture(locnet), &options).unwrap();
        let crop = CropRect::new(37, 21, 201, 170);
        assert!(!model.run(&image, crop).unwrap().candidates.is_empty());

        // Same crop, then other crops (smaller, larger, the whole image: reserved at load).
        for crop in [crop, CropRect::new(100, 60, 140, 90), CropRect::full(w, h), crop] {
            let pre = allocations(|| model.preprocess(&image, crop).unwrap());
            let dense_run = allocations(|| model.run_dense().unwrap());
            let prepare = allocations(|| model.prepare_locnet_input().unwrap());
            let locnet_run = allocations(|| model.run_locnet().unwrap());
            let mut found = 0;
            let decode = allocations(|| found = model.decode().unwrap().candidates.len());
            assert_eq!((pre, prepare, decode), (0, 0, 0), "{dense} {crop:?}: preprocess, LocNet input, decode");
            assert!(found > 0);
            eprintln!("{dense} + {locnet} {crop:?}: ort allocations per run: dense {dense_run}, LocNet {locnet_run}");
        }
    }
}

//! The memory a full matrix (eps = 0) takes, measured: a counting global
//! allocator records the peak heap of stored full-matrix solves, which
//! `quad::full_matrix_bytes` and `pipeline::full_matrix_bytes` (the bound
//! behind the memory caps of `wavrad solve`, `render` and `flatland solve`)
//! must bound from above, by at most a factor of 2 (measured: 1.2–1.7, the
//! loosest on the smallest solves, where the fixed part weighs most). The
//! streamed full matrix of a one-bounce scene stores no coefficients: its
//! peak stays under the bound (it moves with the threads' scheduling).
//!
//! The tests run one after another (a lock), so that each peak is its own.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::Mutex;

use wavrad::basis::Basis;
use wavrad::flatland::{solve_scene, FlatlandWorld, Options, Scene as FlatScene, Visibility};
use wavrad::hierarchy::{
    project_kernel, project_kernel_streaming, RefineParams, Silent, SolveParams,
};
use wavrad::pipeline::full_matrix_bytes;
use wavrad::quad::{QuadWorld, Scene};

/// The system allocator, counting the bytes live and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = System.alloc(layout);
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Relaxed) + layout.size();
            PEAK.fetch_max(live, Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        System.dealloc(p, layout);
        LIVE.fetch_sub(layout.size(), Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// The peak heap `f` adds to what is live when it starts, and its result.
fn peak_of<T>(f: impl FnOnce() -> T) -> (u128, T) {
    let base = LIVE.load(Relaxed);
    PEAK.store(base, Relaxed);
    let out = f();
    ((PEAK.load(Relaxed) - base) as u128, out)
}

fn eps0(level: u8) -> RefineParams {
    RefineParams {
        eps: 0.0,
        max_level: level,
        ..RefineParams::default()
    }
}

#[test]
fn quad_full_matrix_bytes_is_the_measured_peak() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for (scene, basis, level) in [
        ("parallel", "haar", 3u8),
        ("parallel", "m2", 3),
        ("parallel", "m3", 2),
        ("perpendicular", "m4", 2),
        ("cube", "haar", 2),
        ("cube", "m2", 2),
        ("cube", "f2", 2),
    ] {
        let world = QuadWorld::new(Scene::builtin(scene).unwrap(), 0);
        let b = Basis::from_name(basis).unwrap();
        let bound = wavrad::quad::full_matrix_bytes(&world, &b, level);
        let (peak, hs) =
            peak_of(|| project_kernel(&world, &b, &eps0(level), &SolveParams::default()));
        let ratio = bound as f64 / peak as f64;
        eprintln!(
            "{scene} {basis} L{level}: {} links, peak {peak} B, bound {bound} B ({ratio:.2})",
            hs.links.len()
        );
        assert!(
            (1.0..=2.0).contains(&ratio),
            "{scene} {basis} L{level}: bound {bound} against a peak of {peak}"
        );
        // The bound counts every linked pair at the finest level, and the
        // receiver being refined once more.
        let m4 = (b.m() as u128).pow(4);
        let node_pairs = 1u128 << (4 * level as u32);
        assert_eq!(
            bound,
            hs.links.len() as u128 * wavrad::pipeline::link_bytes(m4 as usize)
                + wavrad::pipeline::receiver_bytes(&world, node_pairs, m4 as usize)
        );
        // One copy of the coefficients (a formula the bound replaces) falls
        // short of the peak: the links' records and the caches' entries come
        // on top, and the receiver being refined holds a second copy of its
        // coefficients for a moment.
        // The surfaces² formula (printed) is 0.02–1.1 of the peak: no bound.
        let surfaces = world.scene.quads.len() as u128;
        let squared = surfaces.pow(2) << (4 * level as u32);
        eprintln!(
            "  surfaces² formula / peak {:.2}",
            (squared * m4 * 8) as f64 / peak as f64
        );
        // The bound is above the peak (it is what refuses runs up front).
        assert!(bound > peak, "{scene} {basis}: bound {bound}, peak {peak}");
        assert!(hs.links.len() as u128 * m4 * 8 < peak, "{scene} {basis}");
        drop(hs);
        if matches!(scene, "parallel" | "perpendicular") {
            let (streamed, hs) = peak_of(|| {
                project_kernel_streaming(&world, &b, &eps0(level), &SolveParams::default(), &Silent)
            });
            eprintln!("  streamed: peak {streamed} B");
            assert!(hs.links.is_empty());
            // Without the coefficients it stays below the stored solve's bound
            // (perpendicular M4 is the closest: 0.77 of it, and 0.97 of the
            // stored peak, where the fixed part is most of both; the streamed
            // peak moves with the threads' scheduling, so the stored peak is
            // too near to assert against).
            assert!(
                streamed < bound,
                "{scene} {basis}: streamed {streamed}, bound {bound}"
            );
        }
    }
}

#[test]
fn flatland_full_matrix_bytes_is_the_measured_peak() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for (file, basis, level) in [
        ("room", "haar", 6u8),
        ("room", "m2", 6),
        ("room", "m3", 5),
        ("parallel", "m2", 7),
        ("occluded", "m2", 5),
    ] {
        let path = format!("flatland_scenes/{file}.json");
        let scene = FlatScene::load(std::path::Path::new(&path)).unwrap();
        let b = Basis::from_name(basis).unwrap();
        let world = FlatlandWorld::new(scene.clone(), Visibility::default());
        let m2 = b.m() * b.m();
        let bound = full_matrix_bytes(&world, 1u128 << (2 * level as u32), m2);
        let mut o = Options::new(b);
        o.eps = 0.0;
        o.max_level = level;
        let (peak, r) = peak_of(|| solve_scene(&scene, &o, u128::MAX).unwrap());
        let ratio = bound as f64 / peak as f64;
        eprintln!(
            "{file} {basis} L{level}: {} links, peak {peak} B, bound {bound} B ({ratio:.2})",
            r.links.len()
        );
        assert!(
            (1.0..=2.0).contains(&ratio),
            "{file} {basis} L{level}: bound {bound} against a peak of {peak}"
        );
    }
}

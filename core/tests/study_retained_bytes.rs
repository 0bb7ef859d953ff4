//! What a study keeps while it runs, measured with a counting allocator: each cell's kept part
//! (typed, what the summary reads) against its `serde_json::Value` (what the server used to
//! keep), both against the plan's estimate ([`StudyPlan::retained_bytes_per_cell`]); the summary's
//! peak against [`StudyPlan::summary_bytes`]. And the kept path gives the very same lines and
//! summary as the `Value` path. One test, so that no other test allocates while it counts.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use hddas_core::RunSpec;
use hddas_core::analysis::study::{KeptCell, Study, StudyPlan, StudyRequest};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: forwards to the system allocator, only counting the bytes.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
        PEAK.fetch_max(live, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

fn live() -> usize {
    LIVE.load(Ordering::Relaxed)
}

fn plan(study: Study, params: &[(&str, &str)], base: RunSpec) -> StudyPlan {
    let mut req = StudyRequest::defaults(study);
    for (k, v) in params {
        req.set(k, v).unwrap();
    }
    req.plan(&base).unwrap()
}

#[test]
fn kept_cells_are_within_the_estimate_and_give_the_same_lines_and_summary() {
    let short = RunSpec { duration_s: 3.0, transient_s: 1.0, ..RunSpec::default() };
    let cases = [
        (
            "transmissibility",
            plan(
                Study::Transmissibility,
                &[("dampings_ns_per_m", "1200,3600"), ("seeds", "1,2"), ("segment_s", "10")],
                RunSpec { duration_s: 11.0, transient_s: 1.0, ..RunSpec::default() },
            ),
        ),
        ("campbell", plan(Study::Campbell, &[("speed_count", "2"), ("seeds", "1,2")], short.clone())),
        (
            "bench",
            plan(
                Study::Rig,
                &[("base", "spec"), ("seeds", "1,2")],
                RunSpec { duration_s: 6.0, ..hddas_core::presets::Preset::Rig.spec() },
            ),
        ),
        ("sweep", plan(Study::Sweep, &[("speeds_rpm", "200,600"), ("dampings_ns_per_m", "2300")], short.clone())),
        ("compare", plan(Study::Compare, &[], short.clone())),
    ];
    for (name, plan) in cases {
        let mut values = Vec::new();
        let mut kept: Vec<KeptCell> = Vec::new();
        let (mut value_bytes, mut kept_bytes) = (0usize, 0usize);
        for k in 0..plan.cells.len() {
            let before = live();
            let value = plan.run_cell(k, &mut ());
            value_bytes = value_bytes.max(live().saturating_sub(before));
            let before = live();
            let finished = plan.run_cell_kept(k, &mut ());
            assert_eq!(finished.json, serde_json::to_string(&value).unwrap(), "{name} cell {k}: the same JSON");
            assert_eq!(finished.cancelled_at_s, None);
            drop(finished.json);
            kept_bytes = kept_bytes.max(live().saturating_sub(before));
            kept.push(finished.kept);
            values.push(value);
        }
        let estimate = plan.retained_bytes_per_cell() as usize;
        let want = plan.summary(&values).unwrap();
        drop(values);
        let before = live();
        PEAK.store(before, Ordering::Relaxed);
        let summary = plan.summary_of_kept(kept).unwrap();
        let text = serde_json::to_string(&serde_json::json!({ "type": "done", "summary": &summary })).unwrap();
        let summary_peak = PEAK.load(Ordering::Relaxed).saturating_sub(before);
        drop(text);
        assert_eq!(summary, want, "{name}: the summary of kept cells is the summary");
        println!(
            "{name}: a cell as Value {value_bytes} B, kept {kept_bytes} B, estimate {estimate} B; summary peak \
             {summary_peak} B (with the kept cells it consumes), estimate {} B + cells {} B",
            plan.summary_bytes(),
            plan.cells.len() * estimate
        );
        assert!(kept_bytes <= estimate, "{name}: kept {kept_bytes} B > estimate {estimate} B");
        assert!(
            summary_peak <= plan.summary_bytes() as usize + plan.cells.len() * estimate,
            "{name}: summary peak {summary_peak} B over its estimate"
        );
    }
}

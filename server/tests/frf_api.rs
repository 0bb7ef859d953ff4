//! `GET /api/frf` over a real socket: the linear FRF with its phase, and the run's H1 with its
//! coherence, against the core's own computations and closed-form limits.

use crate::common;

use common::*;
use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel};
use hddas_core::analysis::transfer_estimate::{Estimator, Excitation, run_transmissibility};
use hddas_core::{RunSpec, Signal, simulate};

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn frf_endpoint_names_both_readings_and_matches_the_core() {
    let addr = start_server().await;
    let query = "v=2&duration_s=10&seed=3";
    let res = http_get(addr, &format!("/api/frf?{query}"), &[]).await;
    assert_eq!(res.status, 200, "{}", res.text());
    let r = res.json();
    assert_eq!(r["model"], "hdd-as");
    let spec = RunSpec::from_link_pairs(query.split('&').filter_map(|p| p.split_once('='))).unwrap();
    let linear = LinearModel::for_spec(&spec);
    let f: Vec<f64> = r["linear"]["frequency_hz"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    // The linear FRF's phase and magnitude are the core's, point for point.
    let h = linear.frequency_response(FrfInput::Ump, FrfOutput::Eccentricity, &f);
    let curve = &r["linear"]["ump"]["eccentricity_m"];
    for (k, c) in h.iter().enumerate() {
        assert_eq!(curve["phase_deg"][k].as_f64().unwrap(), c.arg().to_degrees());
        assert_eq!(curve["db"][k].as_f64().unwrap(), 20.0 * c.norm().log10());
    }
    // Below the modes the UMP pair only deflects the bearing: e/F → 1/(k_b − k_ump), in phase.
    assert!(curve["phase_deg"][0].as_f64().unwrap().abs() < 1.0, "{}", curve["phase_deg"][0]);
    // Road → body acceleration at f → 0: −ω² (the car follows the road): phase ±180°.
    assert!((r["linear"]["road"]["sprung_accel_mps2"]["phase_deg"][0].as_f64().unwrap().abs() - 180.0).abs() < 2.0);

    // The run's H1 with its coherence: the core's estimate of the same run.
    let run = simulate(&spec, &mut ()).unwrap();
    let est = run_transmissibility(&run, Excitation::Road, Signal::SprungAccel, Estimator::H1, 4.0);
    let m = &r["measured"]["road"]["sprung_accel_mps2"];
    let mf = m["frequency_hz"].as_array().unwrap();
    assert_eq!(r["measured"]["segment_s"], 4.0);
    assert_eq!(r["measured"]["segments"], 3, "8 s after the transient in 4 s segments, 50 % overlap");
    let k0 = est.frequency_hz.iter().position(|&x| x == mf[0].as_f64().unwrap()).unwrap();
    for (j, fj) in mf.iter().enumerate() {
        assert_eq!(fj.as_f64().unwrap(), est.frequency_hz[k0 + j]);
        assert_eq!(m["coherence"][j].as_f64().unwrap(), est.coherence[k0 + j]);
        assert!(est.coherence[k0 + j] >= 0.0 && est.coherence[k0 + j] <= 1.0 + 1e-12);
    }
    assert!(mf.last().unwrap().as_f64().unwrap() <= 200.0);
    // A bad field is refused naming it, like every run endpoint.
    let bad = http_get(addr, "/api/frf?damping_ns_per_m=abc", &[]).await;
    assert_eq!((bad.status, bad.json()["error"]["field"].as_str()), (400, Some("damping_ns_per_m")));
}

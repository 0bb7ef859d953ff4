//! The linear-model transmissibility carried by the websocket `result` message.

use crate::common;

use common::*;
use hddas_core::RunSpec;
use hddas_core::analysis::linear_model::{FrfInput, FrfOutput, LinearModel, log_frequencies_hz};
use hddas_core::analysis::spectrum::to_db;
use serde_json::{Value, json};

fn short_spec() -> Value {
    json!({ "duration_s": 1.0, "transient_s": 0.5, "seed": 5 })
}

fn curve(v: &Value) -> Vec<f64> {
    v.as_array().expect("array of dB").iter().map(|x| x.as_f64().expect("finite dB")).collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn result_carries_the_linear_model_frequency_response_in_db() {
    let addr = start_server().await;
    let (mut ws, _hello) = connect(addr).await;
    send_json(&mut ws, &json!({ "type": "run", "id": 7, "spec": short_spec() })).await;
    let (run, _) = collect_run(&mut ws, 7).await;
    let result = run.last.expect("a final message");
    assert_eq!(result["type"], "result", "{result}");
    let t = &result["transmissibility"];
    assert!(t.is_object(), "result lacks transmissibility: {result}");

    let freqs = curve(&t["frequency_hz"]);
    assert_eq!(freqs.len(), 200);
    assert!((freqs[0] - 0.1).abs() < 1e-12 && (freqs[199] - 200.0).abs() < 1e-9, "{} … {}", freqs[0], freqs[199]);
    assert!(freqs.windows(2).all(|w| w[1] > w[0]));
    assert_eq!(freqs, log_frequencies_hz(0.1, 200.0, 200));

    let names = ["suspension_deflection_m", "tire_dynamic_load_n", "sprung_accel_mps2", "eccentricity_m"];
    for input in ["road", "ump"] {
        for name in names {
            assert_eq!(curve(&t[input][name]).len(), 200, "{input} → {name}");
        }
    }

    // The same computation done here, from the spec the server ran.
    let spec = RunSpec::from_json_value(short_spec()).unwrap();
    let model = LinearModel::for_spec(&spec);
    let cases = [
        ("road", FrfInput::Road, "suspension_deflection_m", FrfOutput::SuspensionDeflection),
        ("road", FrfInput::Road, "sprung_accel_mps2", FrfOutput::SprungAccel),
        ("ump", FrfInput::Ump, "eccentricity_m", FrfOutput::Eccentricity),
        ("ump", FrfInput::Ump, "tire_dynamic_load_n", FrfOutput::TyreDynamicLoad),
    ];
    for (key, input, name, output) in cases {
        let expected: Vec<f64> =
            model.frequency_response(input, output, &freqs).iter().map(|h| to_db(h.norm())).collect();
        let sent = curve(&t[key][name]);
        let worst = sent.iter().zip(&expected).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst <= 1e-9, "{key} → {name}: worst difference {worst} dB");
    }

    // Physics: a slow road wave lifts the whole car, so the spring barely deflects; deflection
    // per metre of road grows as ω² below the body mode (≈ 1.1 Hz) and peaks near it.
    let deflection = curve(&t["road"]["suspension_deflection_m"]);
    let peak = deflection.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(deflection[0] < peak - 20.0, "0.1 Hz {} dB vs peak {peak} dB", deflection[0]);
    let peak_hz = freqs[deflection.iter().position(|&d| d == peak).unwrap()];
    assert!((0.5..3.0).contains(&peak_hz), "deflection peak at {peak_hz} Hz");
    // Quasi-static end: |H| ≈ (ω/ω_body)², a slope of +40 dB per decade.
    let slope_db_per_decade = (deflection[20] - deflection[0]) / (freqs[20] / freqs[0]).log10();
    assert!((slope_db_per_decade - 40.0).abs() < 4.0, "low-frequency slope {slope_db_per_decade} dB/decade");
}

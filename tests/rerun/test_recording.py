"""Reads a recording written by `hddas simulate --rrd` back with the Rerun Python SDK and
compares it with the run's own JSON report and CSV histories.

Needs `target/debug/hddas` (or `$HDDAS_BIN`) built with `cargo build -p hddas --features rerun` and
`pip install rerun-sdk==0.36.3`. Run from the repository root:

    python3 -m unittest discover -s tests/rerun -p 'test_*.py' -v
"""

import csv
import json
import os
import subprocess
import tempfile
import unittest
from collections import defaultdict
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
# The workspace's debug binary; HDDAS_BIN overrides it (a shared target/ may hold a build
# without the feature by the time the test runs).
BINARY = Path(os.environ.get("HDDAS_BIN", REPO / "target" / "debug" / "hddas"))

# Entity path of every recorded signal except time (the timeline itself), keyed by the CSV
# column name; these are the paths the core's signal list defines.
SIGNAL_PATHS = {
    "road_height_m": "/road/height",
    "sprung_displacement_m": "/vehicle/sprung/displacement",
    "stator_displacement_m": "/vehicle/stator/displacement",
    "rotor_displacement_m": "/vehicle/rotor/displacement",
    "sprung_accel_mps2": "/vehicle/sprung/accel",
    "suspension_deflection_m": "/vehicle/suspension/deflection",
    "tire_dynamic_load_n": "/tire/dynamic_load",
    "tire_vertical_force_n": "/tire/fz",
    "eccentricity_m": "/motor/eccentricity",
    "ump_fy_n": "/ump/fy",
    "ump_fx_n": "/ump/fx",
    "driving_force_n": "/tire/fx",
    "slip_ratio": "/tire/slip",
    "load_torque_nm": "/motor/torque/load",
    "em_torque_nm": "/motor/torque/electromagnetic",
    "current_a_a": "/motor/current/a",
    "current_b_a": "/motor/current/b",
    "current_c_a": "/motor/current/c",
    "rotor_speed_rpm": "/motor/speed",
    "voltage_command_v": "/motor/voltage_command",
    "vehicle_speed_mps": "/vehicle/speed",
}

SPEC_ARGS = ["--duration-s", "3", "--damping-ns-per-m", "3600", "--seed", "7"]


def tensor_values(cell):
    """The flat numbers of a TensorData struct as pyarrow returns it."""
    buffer = cell["buffer"]
    # pyarrow gives a dense union either as its value list or as a (type code, values) pair.
    return buffer[1] if isinstance(buffer, tuple) else buffer


class RecordingOfARun(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        if not BINARY.exists():
            raise unittest.SkipTest(f"{BINARY} missing: run `cargo build -p hddas --features rerun` first")
        try:
            from rerun.experimental import RrdReader
        except ImportError as e:
            raise unittest.SkipTest(f"rerun-sdk==0.36.3 is not installed: {e}")
        cls.tmp = tempfile.TemporaryDirectory()
        rrd = os.path.join(cls.tmp.name, "run.rrd")
        histories = os.path.join(cls.tmp.name, "run.csv")
        out = subprocess.run(
            [str(BINARY), "simulate", *SPEC_ARGS, "--rrd", rrd, "--csv", histories, "--json"],
            check=True, capture_output=True, text=True,
        )
        cls.report = json.loads(out.stdout)
        # The CSV opens with `#` lines (the run's description, share query and spec), as
        # /api/run.csv does; the header and the samples follow.
        with open(histories, newline="") as f:
            rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
        cls.csv = {name: [float(r[name]) for r in rows] for name in rows[0]}
        reader = RrdReader(rrd)
        cls.recordings = reader.recordings()
        cls.blueprints = reader.blueprints()
        # Entity path -> list of record batches (a long column may arrive split in chunks).
        cls.chunks = defaultdict(list)
        for chunk in reader.stream().to_chunks():
            cls.chunks[chunk.entity_path].append(chunk)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def column(self, path, component):
        """(times_ns, values) of a scalar entity, sorted by time."""
        pairs = []
        for chunk in self.chunks[path]:
            batch = chunk.to_record_batch()
            names = batch.schema.names
            if component not in names:
                continue
            times = batch.column(names.index("time")).cast("int64").to_pylist()
            values = batch.column(names.index(component)).to_pylist()
            pairs += [(t, v[0]) for t, v in zip(times, values)]
        pairs.sort()
        return [t for t, _ in pairs], [v for _, v in pairs]

    def static_value(self, path, component):
        for chunk in self.chunks[path]:
            batch = chunk.to_record_batch()
            if component in batch.schema.names:
                return batch.column(batch.schema.names.index(component)).to_pylist()[0]
        self.fail(f"{path} has no {component}")

    def test_one_recording_with_a_blueprint(self):
        self.assertEqual(len(self.recordings), 1)
        self.assertEqual(self.recordings[0].application_id, "hddas_lab")
        self.assertIn("s7", self.recordings[0].recording_id)
        self.assertIn("c3600", self.recordings[0].recording_id)
        self.assertEqual(len(self.blueprints), 1)

    def test_every_recorded_signal_is_known_here(self):
        unknown = set(self.csv) - set(SIGNAL_PATHS) - {"time_s"}
        self.assertEqual(unknown, set(), "new signals: add their entity paths to SIGNAL_PATHS")

    def test_every_signal_has_one_row_per_sample(self):
        samples = self.report["samples"]
        self.assertEqual(samples, len(self.csv["time_s"]))
        # 3 s at the default 1000 Hz: samples at k/1000 s for k = 0 .. 2999.
        self.assertEqual(samples, 3000)
        for name, path in SIGNAL_PATHS.items():
            with self.subTest(path=path):
                self.assertIn(path, self.chunks)
                rows = sum(c.num_rows for c in self.chunks[path] if not c.is_static)
                self.assertEqual(rows, samples)

    def test_time_axis_is_simulation_time(self):
        times_ns, _ = self.column("/vehicle/sprung/accel", "Scalars:scalars")
        expected = [round(t * 1e9) for t in self.csv["time_s"]]
        self.assertEqual(times_ns, expected)

    def test_sprung_accel_matches_the_histories_exactly(self):
        _, values = self.column("/vehicle/sprung/accel", "Scalars:scalars")
        reference = self.csv["sprung_accel_mps2"]
        # The CSV prints shortest round-trip decimals, so equality is exact.
        for k in [0, 1, 500, 1234, 2998, 2999]:
            self.assertEqual(values[k], reference[k], f"sample {k}")
        self.assertEqual(values, reference)

    def test_indices_match_the_report(self):
        indices = self.report["indices"]
        self.assertEqual(len(indices), 6)
        for name, value in indices.items():
            with self.subTest(index=name):
                self.assertEqual(self.static_value(f"/indices/{name}", "Scalars:scalars")[0], value)

    def test_modes_match_the_report(self):
        modes = self.report["natural_frequencies"]
        self.assertGreaterEqual(len(modes), 2)
        for mode in modes:
            segment = "".join(c.lower() if c.isascii() and c.isalnum() else "_" for c in mode["name"])
            segment = "_".join(p for p in segment.split("_") if p)
            with self.subTest(mode=mode["name"]):
                value = self.static_value(f"/modes/{segment}", "Scalars:scalars")[0]
                self.assertEqual(value, mode["natural_frequency_hz"])

    def test_spec_and_link_are_the_run(self):
        spec_text = self.static_value("/run/spec", "TextDocument:text")[0]
        self.assertEqual(json.loads(spec_text), self.report["spec"])
        link = self.static_value("/run/link", "TextDocument:text")[0]
        self.assertEqual(link, "/?" + self.report["query"])
        self.assertIn("damping_ns_per_m=3600", link)
        self.assertIn("seed=7", link)

    def test_spectrum_is_the_hann_amplitude_spectrum_on_a_hertz_axis(self):
        import numpy as np

        freqs = tensor_values(self.static_value("/spectra/sprung_accel_mps2", "BarChart:abscissa")[0])
        amps = tensor_values(self.static_value("/spectra/sprung_accel_mps2", "BarChart:values")[0])
        # Record after the 2 s transient: n = 1000 samples at 1000 Hz -> bins k·1000/n Hz, k ≤ n/2.
        n = sum(1 for t in self.csv["time_s"] if t >= self.report["spec"]["transient_s"] - 1e-12)
        self.assertEqual(n, 1000)
        np.testing.assert_allclose(freqs, np.arange(n // 2 + 1) * 1000.0 / n, rtol=0, atol=1e-9)
        # Independent reference: mean removed, periodic Hann window, |X_k|·2/Σw (1/Σw at DC
        # and Nyquist), so a sine of amplitude A on a bin shows a line of height A.
        x = np.array(self.csv["sprung_accel_mps2"][-n:])
        w = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n) / n)
        ref = np.abs(np.fft.rfft((x - x.mean()) * w)) * 2 / w.sum()
        ref[0] /= 2
        ref[-1] /= 2
        np.testing.assert_allclose(amps, ref, rtol=1e-9, atol=1e-12 * ref.max())

if __name__ == "__main__":
    unittest.main()

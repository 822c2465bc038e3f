"""endaq-python's shock_spectrum on the record of `cargo bench --bench srs` (BENCHMARKS.md §5).

The same record (1 s at 100 kHz, the decaying five-sine formula of bench/src/lib.rs,
`srs_bench_record`), the same 1/12-octave grid 1 Hz - 10 kHz (160 frequencies), maximax
absolute acceleration at zeta = 0.05, the whole record filtered (`max_time=None`).

    .venv/bin/python bench/srs_endaq.py [--repeat 7]

Prints the median and the fastest of the repeats, in ms.
"""

import argparse
import statistics
import time

import numpy as np
import pandas as pd
from endaq.calc.shock import shock_spectrum

#: (amplitude [m/s2], frequency [Hz], decay time [s]), as SRS_BENCH_PARTS in bench/src/lib.rs
PARTS = [(50.0, 7.0, 0.3), (300.0, 45.0, 0.1), (800.0, 230.0, 0.03), (1500.0, 1100.0, 0.01),
         (600.0, 4700.0, 0.004)]


def record() -> pd.DataFrame:
    t = np.arange(100_000) * 1e-5
    a = sum(amp * np.exp(-t / tau) * np.sin(2 * np.pi * f * t) for amp, f, tau in PARTS)
    return pd.DataFrame({"a": a}, index=pd.Index(t, name="time"))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=7)
    args = parser.parse_args()
    frame = record()
    n = int(np.floor(12 * np.log2(10_000.0) + 1e-9))
    freqs = 2.0 ** (np.arange(n + 1) / 12)
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        shock_spectrum(frame, freqs=freqs, damp=0.05, mode="srs", max_time=None)
        times.append(time.perf_counter() - start)
    print(f"endaq shock_spectrum: {len(frame)} samples, {freqs.size} frequencies "
          f"({freqs[0]:.3f} Hz to {freqs[-1]:.1f} Hz)")
    print(f"  median {1e3 * statistics.median(times):.1f} ms, fastest {1e3 * min(times):.1f} ms "
          f"over {args.repeat} runs")


if __name__ == "__main__":
    main()

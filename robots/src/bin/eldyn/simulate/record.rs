//! Logging of one closed-loop run: CSV rows, the summary statistics, the decimated signals
//! of the plot, and the progress bar.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, IsTerminal, Write};
use std::time::{Duration, Instant};

/// Formats `x` so that it parses back to the same `f64`: plain decimals for moderate
/// magnitudes, exponent notation for tiny or huge ones.
pub fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || (1e-5..1e16).contains(&a) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// One plotted signal: (t, value) points.
pub type Line = Vec<(f64, f64)>;

/// Receives every sample of a run.
pub struct Recorder {
    steps: usize,
    every: usize,
    count: usize,
    csv: Option<BufWriter<File>>,
    csv_error: Option<io::Error>,
    line: String,
    /// q̃ at the last sample.
    pub final_error: Vec<f64>,
    /// max |q̃_i| over all samples.
    pub max_error: Vec<f64>,
    /// max |τ_i| applied over all samples.
    pub max_torque: Vec<f64>,
    envelope: Option<Envelope>,
    /// Extra signals (a controller's state, e.g. θ̂) per sample, and their plot envelope.
    extra: usize,
    extra_envelope: Option<Envelope>,
    progress: Progress,
}

impl Recorder {
    /// A recorder for `steps + 1` samples of a model with coordinates `names`, writing every
    /// `every`-th sample (and the last) to `csv` after its header, and keeping `buckets`
    /// min/max pairs per signal for the plot.
    pub fn new(
        names: &[String],
        extra_names: &[String],
        steps: usize,
        every: usize,
        mut csv: Option<BufWriter<File>>,
        buckets: Option<usize>,
        progress: Progress,
    ) -> io::Result<Recorder> {
        let n = names.len();
        if let Some(w) = csv.as_mut() {
            let mut header = vec!["t".to_string()];
            for prefix in ["q", "qdot", "e", "tau"] {
                header.extend(names.iter().map(|name| format!("{prefix}.{name}")));
            }
            header.extend(extra_names.iter().cloned());
            writeln!(w, "{}", header.join(","))?;
        }
        Ok(Recorder {
            steps,
            every: every.max(1),
            count: 0,
            csv,
            csv_error: None,
            line: String::new(),
            final_error: vec![0.0; n],
            max_error: vec![0.0; n],
            max_torque: vec![0.0; n],
            envelope: buckets.map(|b| Envelope::new(2 * n, (steps + 1).div_ceil(b.max(1)))),
            extra: extra_names.len(),
            extra_envelope: buckets
                .filter(|_| !extra_names.is_empty())
                .map(|b| Envelope::new(extra_names.len(), (steps + 1).div_ceil(b.max(1)))),
            progress,
        })
    }

    /// Records the sample at time `t`.
    pub fn record(&mut self, t: f64, q: &[f64], qd: &[f64], e: &[f64], tau: &[f64], extra: &[f64]) {
        let k = self.count;
        self.count += 1;
        for (i, (ei, ti)) in e.iter().zip(tau).enumerate() {
            self.final_error[i] = *ei;
            self.max_error[i] = self.max_error[i].max(ei.abs());
            self.max_torque[i] = self.max_torque[i].max(ti.abs());
        }
        if let Some(env) = self.envelope.as_mut() {
            env.push(t, e.iter().chain(tau));
        }
        let extra = &extra[..self.extra.min(extra.len())];
        if let Some(env) = self.extra_envelope.as_mut() {
            env.push(t, extra.iter());
        }
        if k % self.every == 0 || k == self.steps {
            if let (Some(w), None) = (self.csv.as_mut(), self.csv_error.as_ref()) {
                let line = &mut self.line;
                line.clear();
                line.push_str(&number(t));
                for x in q.iter().chain(qd).chain(e).chain(tau).chain(extra) {
                    // Writing to a String cannot fail.
                    let _ = write!(line, ",{}", number(*x));
                }
                line.push('\n');
                if let Err(err) = w.write_all(line.as_bytes()) {
                    self.csv_error = Some(err);
                }
            }
        }
        if k % 1024 == 0 {
            self.progress.tick(k);
        }
    }

    /// Clears the progress bar and flushes the CSV; the first write error, if any.
    pub fn finish(&mut self) -> io::Result<()> {
        self.progress.clear();
        if let Some(env) = self.envelope.as_mut() {
            env.flush();
        }
        if let Some(env) = self.extra_envelope.as_mut() {
            env.flush();
        }
        if let Some(err) = self.csv_error.take() {
            return Err(err);
        }
        match self.csv.as_mut() {
            Some(w) => w.flush(),
            None => Ok(()),
        }
    }

    /// The plotted extra signals (empty without any).
    pub fn extra_series(&self) -> &[Line] {
        match &self.extra_envelope {
            Some(env) => &env.series,
            None => &[],
        }
    }

    /// The plotted signals: the n position errors, then the n torques, as (t, value) points.
    pub fn plot_series(&self) -> (&[Line], &[Line]) {
        match &self.envelope {
            Some(env) => env.series.split_at(env.series.len() / 2),
            None => (&[], &[]),
        }
    }
}

/// Min/max decimation: each bucket of `size` consecutive samples contributes its minimum
/// and its maximum (in time order), so an oscillation faster than the plot's resolution
/// still shows as a band instead of aliasing.
struct Envelope {
    size: usize,
    filled: usize,
    lo: Vec<(f64, f64)>,
    hi: Vec<(f64, f64)>,
    series: Vec<Line>,
}

impl Envelope {
    fn new(signals: usize, size: usize) -> Envelope {
        Envelope {
            size: size.max(1),
            filled: 0,
            lo: vec![(0.0, 0.0); signals],
            hi: vec![(0.0, 0.0); signals],
            series: vec![Vec::new(); signals],
        }
    }

    fn push<'a>(&mut self, t: f64, values: impl Iterator<Item = &'a f64>) {
        for ((lo, hi), v) in self.lo.iter_mut().zip(self.hi.iter_mut()).zip(values) {
            if self.filled == 0 || *v < lo.1 {
                *lo = (t, *v);
            }
            if self.filled == 0 || *v > hi.1 {
                *hi = (t, *v);
            }
        }
        self.filled += 1;
        if self.filled == self.size {
            self.flush();
        }
    }

    fn flush(&mut self) {
        if self.filled == 0 {
            return;
        }
        for ((lo, hi), out) in self.lo.iter().zip(&self.hi).zip(&mut self.series) {
            let (first, second) = if lo.0 <= hi.0 { (lo, hi) } else { (hi, lo) };
            out.push(*first);
            if second.0 != first.0 {
                out.push(*second);
            }
        }
        self.filled = 0;
    }
}

/// A progress bar on standard error, drawn only when standard error is a terminal and the
/// run has lasted longer than half a second.
pub struct Progress {
    enabled: bool,
    start: Instant,
    last: Option<Instant>,
    total: usize,
    t_end: f64,
}

const BAR: usize = 30;

impl Progress {
    /// A bar for `total` steps ending at time `t_end`.
    pub fn new(total: usize, t_end: f64) -> Progress {
        Progress {
            enabled: io::stderr().is_terminal(),
            start: Instant::now(),
            last: None,
            total: total.max(1),
            t_end,
        }
    }

    /// Redraws the bar at step `k` (at most ten times a second).
    fn tick(&mut self, k: usize) {
        if !self.enabled {
            return;
        }
        let now = Instant::now();
        let elapsed = now.duration_since(self.start);
        if elapsed < Duration::from_millis(500) {
            return;
        }
        if let Some(last) = self.last {
            if now.duration_since(last) < Duration::from_millis(100) {
                return;
            }
        }
        self.last = Some(now);
        let frac = (k as f64 / self.total as f64).clamp(0.0, 1.0);
        let done = (frac * BAR as f64).round() as usize;
        let eta = if k > 0 {
            elapsed.as_secs_f64() * (self.total - k.min(self.total)) as f64 / k as f64
        } else {
            0.0
        };
        let mut err = io::stderr().lock();
        let _ = write!(
            err,
            "\r[{}{}] {:3.0}%  t = {:.2} of {} s  ETA {:.0} s ",
            "#".repeat(done),
            "-".repeat(BAR - done),
            100.0 * frac,
            frac * self.t_end,
            self.t_end,
            eta
        );
        let _ = err.flush();
    }

    /// Erases the bar if it was drawn.
    fn clear(&mut self) {
        if self.last.take().is_some() {
            let mut err = io::stderr().lock();
            let _ = write!(err, "\r{}\r", " ".repeat(BAR + 60));
            let _ = err.flush();
        }
    }
}

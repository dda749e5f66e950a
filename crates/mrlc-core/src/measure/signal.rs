//! Small least-squares and signal helpers of the cycle estimator: a line's
//! zero, a parabola's vertex, a slope shared by several event series, a
//! running mean over uneven samples, quantiles.

/// A least-squares straight line y ≈ y_mean + slope·(x − x_mean).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Line {
    pub x_mean: f64,
    pub y_mean: f64,
    pub slope: f64,
    /// Standard error of the slope (0 with two points).
    pub slope_std: f64,
    /// Standard deviation of the residuals (n − 2 degrees of freedom; 0 with two points).
    pub residual_std: f64,
    /// Σ(x − x_mean)².
    pub sxx: f64,
}

impl Line {
    /// The line through (x, y); `None` with fewer than two points or all x equal.
    pub(crate) fn fit(x: &[f64], y: &[f64]) -> Option<Line> {
        let n = x.len();
        if n < 2 {
            return None;
        }
        let x_mean = x.iter().sum::<f64>() / n as f64;
        let y_mean = y.iter().sum::<f64>() / n as f64;
        let (mut sxy, mut sxx) = (0.0, 0.0);
        for (&a, &b) in x.iter().zip(y) {
            sxy += (a - x_mean) * (b - y_mean);
            sxx += (a - x_mean) * (a - x_mean);
        }
        let slope = sxy / sxx;
        if !(sxx > 0.0 && slope.is_finite()) {
            return None;
        }
        let rss: f64 = x
            .iter()
            .zip(y)
            .map(|(&a, &b)| (b - y_mean - slope * (a - x_mean)).powi(2))
            .sum();
        let residual_std = if n > 2 {
            (rss / (n - 2) as f64).sqrt()
        } else {
            0.0
        };
        Some(Line {
            x_mean,
            y_mean,
            slope,
            slope_std: residual_std / sxx.sqrt(),
            residual_std,
            sxx,
        })
    }

    /// The value at `x`.
    pub(crate) fn at(&self, x: f64) -> f64 {
        self.y_mean + self.slope * (x - self.x_mean)
    }

    /// Standard error of the fitted value at `x`.
    pub(crate) fn std_at(&self, x: f64, n: usize) -> f64 {
        self.residual_std * (1.0 / n as f64 + (x - self.x_mean).powi(2) / self.sxx).sqrt()
    }

    /// Where the line crosses zero, if it is not flat.
    pub(crate) fn zero(&self) -> Option<f64> {
        let z = self.x_mean - self.y_mean / self.slope;
        (self.slope != 0.0 && z.is_finite()).then_some(z)
    }
}

/// A least-squares parabola through the samples around an extreme.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ParabolaPeak {
    /// The vertex value, rad.
    pub value: f64,
    /// RMS residual of the samples about the parabola, rad.
    pub residual_rms: f64,
    /// Samples in the fit.
    pub samples: usize,
}

/// The least-squares parabola through the samples within `half_window` of
/// sample `i`, if it has a vertex of the asked kind (a maximum when
/// `maximum`) inside the window and at least five samples.
pub(crate) fn parabola_peak(
    t: &[f64],
    y: &[f64],
    i: usize,
    half_window: f64,
    maximum: bool,
) -> Option<ParabolaPeak> {
    let centre = t[i];
    let lo = t.partition_point(|&v| v < centre - half_window);
    let hi = t.partition_point(|&v| v <= centre + half_window);
    if hi - lo < 5 {
        return None;
    }
    // Normal equations of y ≈ c0 + c1·u + c2·u², u scaled to [-1, 1].
    let mut s = [0.0; 5];
    let mut r = [0.0; 3];
    for k in lo..hi {
        let u = (t[k] - centre) / half_window;
        let mut p = 1.0;
        for (j, sj) in s.iter_mut().enumerate() {
            *sj += p;
            if j < 3 {
                r[j] += p * y[k];
            }
            p *= u;
        }
    }
    let m = [[s[0], s[1], s[2]], [s[1], s[2], s[3]], [s[2], s[3], s[4]]];
    let [c0, c1, c2] = solve3(m, r)?;
    let vertex = -c1 / (2.0 * c2);
    let right_kind = if maximum { c2 < 0.0 } else { c2 > 0.0 };
    if !right_kind || !vertex.is_finite() || vertex.abs() > 1.0 {
        return None;
    }
    let rss: f64 = (lo..hi)
        .map(|k| {
            let u = (t[k] - centre) / half_window;
            (y[k] - (c0 + c1 * u + c2 * u * u)).powi(2)
        })
        .sum();
    Some(ParabolaPeak {
        value: c0 - c1 * c1 / (4.0 * c2),
        residual_rms: (rss / (hi - lo) as f64).sqrt(),
        samples: hi - lo,
    })
}

/// Cramer's rule for a 3×3 system; `None` when singular.
pub(crate) fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let mut out = [0.0; 3];
    for (col, o) in out.iter_mut().enumerate() {
        let mut a = m;
        for row in 0..3 {
            a[row][col] = r[row];
        }
        *o = det(a) / d;
    }
    Some(out)
}

/// A least-squares slope shared by several series of equally spaced events
/// (each its own intercept), with its standard error from the residuals and
/// the uncertainty the events' resolutions leave.
pub(crate) struct SlopeFit {
    pub slope: f64,
    pub slope_std: f64,
    /// The slope's uncertainty from the events' resolutions rᵢ: if each
    /// event may be off by up to its rᵢ, in any pattern (a slow drift of the
    /// sampling phase puts them on a line of their own), the slope may be off
    /// by up to Σrᵢ·|kᵢ − k̄|/Σ(kᵢ − k̄)²; this is that bound over √3 (the
    /// standard deviation of an error spread evenly within it), so that two
    /// of it cover the bound.
    pub resolution_std: f64,
    pub residual_rms: f64,
}

/// The common slope of `series` (event times against their index), whose
/// events have the resolutions `resolutions` (series by series, the same
/// lengths; missing values count as 0).
pub(crate) fn common_slope(series: &[&[f64]], resolutions: &[&[f64]]) -> SlopeFit {
    let (mut sxy, mut sxx, mut count, mut groups) = (0.0, 0.0, 0usize, 0usize);
    let mut bound = 0.0;
    for (g, s) in series.iter().enumerate().filter(|(_, s)| s.len() >= 2) {
        let n = s.len() as f64;
        let k_mean = (n - 1.0) / 2.0;
        let t_mean = s.iter().sum::<f64>() / n;
        for (k, &v) in s.iter().enumerate() {
            sxy += (k as f64 - k_mean) * (v - t_mean);
            sxx += (k as f64 - k_mean).powi(2);
            let r = resolutions
                .get(g)
                .and_then(|r| r.get(k))
                .copied()
                .unwrap_or(0.0);
            bound += r * (k as f64 - k_mean).abs();
        }
        count += s.len();
        groups += 1;
    }
    let slope = sxy / sxx;
    let mut rss = 0.0;
    for s in series.iter().filter(|s| s.len() >= 2) {
        let n = s.len() as f64;
        let k_mean = (n - 1.0) / 2.0;
        let t_mean = s.iter().sum::<f64>() / n;
        for (k, &v) in s.iter().enumerate() {
            rss += (v - t_mean - slope * (k as f64 - k_mean)).powi(2);
        }
    }
    let dof = count.saturating_sub(groups + 1).max(1) as f64;
    SlopeFit {
        slope,
        slope_std: (rss / dof / sxx).sqrt(),
        resolution_std: bound / sxx / 3f64.sqrt(),
        residual_rms: (rss / count as f64).sqrt(),
    }
}

pub(crate) fn mean_and_std(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The q-quantile of `v` (nearest rank on a sorted copy).
pub(crate) fn quantile(v: &[f64], q: f64) -> f64 {
    quantiles(v, [q])[0]
}

/// Several quantiles of one sample, sorting it once.
pub(crate) fn quantiles<const N: usize>(v: &[f64], q: [f64; N]) -> [f64; N] {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    q.map(|q| s[((s.len() - 1) as f64 * q).round() as usize])
}

/// Running mean of a sampled signal over a window, from its cumulative
/// trapezoid integral (exact for the piecewise-linear interpolant, so uneven
/// sampling needs no resampling).
pub(crate) struct RunningMean<'a> {
    t: &'a [f64],
    x: &'a [f64],
    integral: Vec<f64>,
}

impl<'a> RunningMean<'a> {
    pub(crate) fn new(t: &'a [f64], x: &'a [f64]) -> Self {
        let mut integral = Vec::with_capacity(t.len());
        let mut acc = 0.0;
        integral.push(0.0);
        for i in 1..t.len() {
            acc += 0.5 * (t[i] - t[i - 1]) * (x[i] + x[i - 1]);
            integral.push(acc);
        }
        RunningMean { t, x, integral }
    }

    fn integral_at(&self, time: f64) -> f64 {
        let k = self
            .t
            .partition_point(|&v| v <= time)
            .clamp(1, self.t.len() - 1)
            - 1;
        let dt = time - self.t[k];
        let h = self.t[k + 1] - self.t[k];
        let x_at = self.x[k] + (self.x[k + 1] - self.x[k]) * dt / h;
        self.integral[k] + 0.5 * dt * (self.x[k] + x_at)
    }

    /// Mean over a window of `width` centred on `time`, shifted to stay
    /// inside the log at its ends.
    pub(crate) fn over(&self, time: f64, width: f64) -> f64 {
        let (first, last) = (self.t[0], self.t[self.t.len() - 1]);
        let width = width.min(last - first);
        // Not `clamp`: last − (last − first) may round below `first`.
        let a = (time - 0.5 * width).min(last - width).max(first);
        let b = a + width;
        (self.integral_at(b) - self.integral_at(a)) / width
    }
}

/// The exact (Clopper-Pearson) two-sided confidence interval of a binomial
/// proportion: `k` events in `n` trials, at `confidence` (0.95): the `p`
/// at which `P(X >= k) = alpha / 2` and the one at which
/// `P(X <= k) = alpha / 2`, found by bisection on the binomial tails
/// (summed in logarithms; exact to the bisection's 1e-12). `(0, 1)` for
/// `n = 0`.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let tail = (1.0 - confidence) / 2.0;
    // P(X <= k) for X ~ Binomial(n, p).
    let cdf = |k: u64, p: f64| -> f64 {
        if p <= 0.0 {
            return 1.0;
        }
        if p >= 1.0 {
            return if k >= n { 1.0 } else { 0.0 };
        }
        let (lp, lq) = (p.ln(), (1.0 - p).ln());
        let mut log_choose = 0.0; // ln C(n, 0)
        let mut sum = 0.0;
        for i in 0..=k.min(n) {
            if i > 0 {
                log_choose += ((n - i + 1) as f64).ln() - (i as f64).ln();
            }
            sum += (log_choose + i as f64 * lp + (n - i) as f64 * lq).exp();
        }
        sum.min(1.0)
    };
    // The p in (0, 1) where `f`, monotone in p, crosses `target`.
    let bisect = |f: &dyn Fn(f64) -> f64, increasing: bool| {
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        while hi - lo > 1e-12 {
            let mid = 0.5 * (lo + hi);
            if (f(mid) < tail) == increasing {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    // Lower: P(X >= k) = 1 - P(X <= k - 1) grows with p.
    let lower = if k == 0 { 0.0 } else { bisect(&|p| 1.0 - cdf(k - 1, p), true) };
    // Upper: P(X <= k) falls with p.
    let upper = if k >= n { 1.0 } else { bisect(&|p| cdf(k, p), false) };
    (lower, upper)
}

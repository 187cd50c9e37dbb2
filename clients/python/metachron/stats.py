"""Statistics of a few noise seeds, as the results pages and the client report them: mean,
standard error and the 95 % Student interval of a group, and Welch's t-test between two.
Standard library only (Debian's python3 has no scipy for every user)."""
import math
import statistics

# Student's t, two-sided 95 %, by degrees of freedom; 1.96 beyond the table.
T975 = {1: 12.706, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 7: 2.365, 8: 2.306, 9: 2.262, 10: 2.228}


def stats(values):
    """mean, SE, n, and the 95 % interval (Student's t) of a group's per-run values; SE and the
    interval are NaN below two values."""
    v = list(values)
    n, mean = len(v), statistics.mean(v)
    if n < 2:
        return mean, math.nan, n, (math.nan, math.nan)
    se = statistics.stdev(v) / math.sqrt(n)
    t = T975.get(n - 1, 1.96)
    return mean, se, n, (mean - t * se, mean + t * se)


def incomplete_beta(a, b, x):
    """The regularized incomplete beta function I_x(a, b), by its continued fraction (Lentz)."""
    if x <= 0 or x >= 1:
        return 0.0 if x <= 0 else 1.0
    if x > (a + 1) / (a + b + 2):
        return 1.0 - incomplete_beta(b, a, 1 - x)
    front = math.exp(math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)) / a
    f, c, d = 1.0, 1.0, 0.0
    for i in range(400):
        m = i // 2
        if i == 0:
            num = 1.0
        elif i % 2 == 0:
            num = m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m))
        else:
            num = -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1))
        d = 1.0 + num * d
        d = 1.0 / (d if abs(d) > 1e-300 else 1e-300)
        c = 1.0 + num / (c if abs(c) > 1e-300 else 1e-300)
        f *= c * d
        if abs(c * d - 1.0) < 1e-14:
            break
    return front * (f - 1.0)


def welch(a, b):
    """Welch's t of mean(a) - mean(b), its Welch-Satterthwaite dof, and the one-sided p that a's
    mean is not above b's (Student's t tail)."""
    va, vb = statistics.variance(a) / len(a), statistics.variance(b) / len(b)
    t = (statistics.mean(a) - statistics.mean(b)) / math.sqrt(va + vb)
    dof = (va + vb) ** 2 / (va ** 2 / (len(a) - 1) + vb ** 2 / (len(b) - 1))
    p = 0.5 * incomplete_beta(dof / 2, 0.5, dof / (dof + t * t))
    return t, dof, (p if t > 0 else 1 - p)

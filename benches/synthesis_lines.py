"""How far the simulator's line-spectrum synthesis is from the continuous spectrum it draws.

`gfins simulate` draws each sensor's noise on L = 4N Fourier lines (spacing fs/L = 1/(4T),
src/synthesis/noise.rs): the record's covariance is the model's periodised over 4T. This
computes, for the HF model (models/hf.toml, fs 100 Hz, T 500 s), the expected value of three
statistics of the drawn process — the variance of a double integral at t (the orientation
error from angular acceleration), the Allan variance at tau, the variance of a single integral
at t (the angular velocity error) — as sums over the lines, sum_k S_k |K(f_k)|^2 with S_k the
bin integrals the generator uses, for L = 2N, 4N and 64N (the last standing for the continuous
spectrum), and prints the ratios. (The gain from a sensor to an output is a constant factor and
cancels.)

It also tries a circulant embedding of the exact autocovariance at L = 2N, which would be
exact at half the FFT work, and prints how much of its eigenvalues is negative.

Last, a split synthesis that would halve the generator's work without the 2N draw's bias: the
lines below f_c = 16/T at the finer spacing 1/(16T) (256 lines, drawn by a small FFT and
interpolated), the rest on the 2N lines (spacing 1/(2T)), each line's bin clipped at f_c so the
power is the model's. Its expectations against 64N, for HF, the HF single power law and LF.

usage: python synthesis_lines.py
"""
import numpy as np

FS, T = 100.0, 500.0
N = int(FS * T)


def psd(f):
    """models/hf.toml: white 7.9e-7, 3.44e-7 f^-2 ASD above 17 mHz, 1.55e-4 f^-1/2 below, from 1/T."""
    f = np.asarray(f, float)
    safe = np.maximum(f, 1e-300)
    g = np.where(f > 0, (7.9e-7) ** 2, 0.0)
    g = g + np.where(f >= 0.017, (3.44e-7) ** 2 * safe ** -4.0, 0.0)
    g = g + np.where((f >= 1 / T) & (f < 0.017), (1.55e-4) ** 2 / safe, 0.0)
    return g


def lines(L, sub=64):
    """Line frequencies and bin integrals over [(k - 1/2), (k + 1/2)] fs/L (half bins at the ends)."""
    df = FS / L
    k = np.arange(L // 2 + 1)
    u = (np.arange(sub) + 0.5) / sub - 0.5
    f = (k[:, None] + u[None, :]) * df
    s = psd(np.clip(f, 0, FS / 2)).mean(axis=1) * df
    s[0] *= 0.5
    s[-1] *= 0.5
    return k * df, s


def double_integral(f, t):
    """|∫_0^t (t - u) e^{iωu} du|², t⁴/4 at f = 0."""
    w = 2 * np.pi * np.where(f == 0, 1.0, f)
    k = np.abs(1j * t / w - (np.exp(1j * w * t) - 1) / w ** 2) ** 2
    return np.where(f == 0, t ** 4 / 4, k)


def single_integral(f, t):
    """|∫_0^t e^{iωu} du|², t² at f = 0."""
    w = 2 * np.pi * np.where(f == 0, 1.0, f)
    return np.where(f == 0, t ** 2, np.abs((np.exp(1j * w * t) - 1) / w) ** 2)


def allan(f, tau):
    x = np.pi * f * tau
    return 2 * np.sin(x) ** 4 / np.where(x == 0, 1e-30, x) ** 2


def main():
    cases = [(f"orientation variance at t = {t:g} s", double_integral, t) for t in (62.5, 125, 250, 500)]
    cases += [(f"Allan variance at tau = {t:g} s", allan, t) for t in (1, 10, 100, 125)]
    cases += [(f"angular-velocity variance at t = {t:g} s", single_integral, t) for t in (125, 500)]
    res = {}
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        for mult in (2, 4, 64):
            f, s = lines(mult * N)
            res[mult] = [np.sum(s * kern(f, t)) for _, kern, t in cases]
    print(f"{'statistic':42s}  2N/64N   4N/64N")
    for i, (name, _, _) in enumerate(cases):
        print(f"{name:42s}  {res[2][i] / res[64][i]:.4f}   {res[4][i] / res[64][i]:.4f}")
    # Circulant embedding (Davies & Harte) of the autocovariance at L = 2N: the autocovariance
    # from 16N lines (an inverse real FFT of the bin integrals), mirrored, its eigenvalues by a
    # real FFT. Exact where they are all >= 0.
    with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
        f, s = lines(16 * N)
    spec = s.copy()
    spec[1:-1] *= 0.5
    r = np.fft.irfft(spec, n=16 * N) * (16 * N)
    c = np.concatenate([r[: N + 1], r[1:N][::-1]])
    lam = np.fft.rfft(c).real
    neg = -lam[lam < 0].sum() / np.abs(lam).sum()
    print(f"circulant embedding at 2N: negative eigenvalues {100 * neg:.1f} % of their absolute sum")


def psd_hf_power_law(f):
    """models/hf-power-law.toml: ASD 3.3e-6 f^-1.2 from 1/T (T = 500 s)."""
    f = np.asarray(f, float)
    return np.where(f >= 1 / 500.0, (3.3e-6) ** 2 * np.maximum(f, 1e-300) ** -2.4, 0.0)


def psd_lf(f):
    """models/lf.toml: white 8.0e-10 ASD, 4.67e-8 f^-1.015 ASD from 1/T (T = 10 000 s)."""
    f = np.asarray(f, float)
    safe = np.maximum(f, 1e-300)
    g = np.where(f > 0, (8.0e-10) ** 2, 0.0)
    return g + np.where(f >= 1 / 1e4, (4.67e-8) ** 2 * safe ** -2.03, 0.0)


def band_lines(model, fs, L, lo, hi, sub=64):
    """Lines at spacing fs/L, each the PSD's integral over the part of its bin in [lo, hi)."""
    df = fs / L
    k = np.arange(L // 2 + 1)
    u = (np.arange(sub) + 0.5) / sub - 0.5
    f = (k[:, None] + u[None, :]) * df
    inside = (f >= lo) & (f < hi)
    s = np.where(inside, model(np.clip(f, 0, fs / 2)), 0.0).mean(axis=1) * df
    s[0] *= 0.5
    s[-1] *= 0.5
    return k * df, s


def split():
    """The split synthesis (16N lines below 16/T, 2N above) against today's 4N, both over 64N."""
    print()
    print("split synthesis: 16N lines below f_c = 16/T, 2N lines above (ratios to 64N)")
    for label, model, fs, t_rec in (
        ("HF (models/hf.toml)", psd, 100.0, 500.0),
        ("HF single power law", psd_hf_power_law, 100.0, 500.0),
        ("LF (models/lf.toml)", psd_lf, 1.0, 1e4),
    ):
        n = int(fs * t_rec)
        times = [t_rec * q for q in (0.125, 0.25, 0.5, 1.0)]
        cases = [(f"orientation variance at t = {t:g} s", double_integral, t) for t in times]
        cases += [(f"Allan variance at tau = {t:g} s", allan, t) for t in times[:2]]
        cases += [(f"angular-velocity variance at t = {t:g} s", single_integral, t) for t in times[1::2]]
        fc = 16.0 / t_rec
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            def expect(parts):
                return [sum(np.sum(s * kern(f, t)) for f, s in parts) for _, kern, t in cases]

            ref = expect([band_lines(model, fs, 64 * n, 0.0, np.inf)])
            today = expect([band_lines(model, fs, 4 * n, 0.0, np.inf)])
            both = expect([band_lines(model, fs, 16 * n, 0.0, fc), band_lines(model, fs, 2 * n, fc, np.inf)])
        print(f"{label:42s}  4N/64N   split/64N")
        for i, (name, _, _) in enumerate(cases):
            print(f"  {name:40s}  {today[i] / ref[i]:.4f}   {both[i] / ref[i]:.4f}")


if __name__ == "__main__":
    main()
    split()

"""
q' and q'' from recorded positions by a zero-phase filter, and the torque centred on the samples.

The positions are low-passed forward and backward (scipy.signal.filtfilt, a Butterworth filter
of order ORDER: no phase lag, the magnitude squared), then differentiated by five-point
central differences (fourth order, also without lag). The cut-off is CUTOFF_FACTOR times the
positions' bandwidth (`bandwidth`: below it lies all but SHARE of their power), so the
filter leaves the excitation alone and takes out what lies above it (sensor noise, the
zero-order hold's steps). A filter that lags (a causal one) would pair each torque with the
state of an earlier instant. W and the torque are filtered at that cut-off by `window`, a
zero-phase filter of finite span, so that a sample the model does not fit (a joint that
sticks) reaches no filtered sample beyond the span.
"""

import numpy as np
from scipy import signal

ORDER = 4
CUTOFF_FACTOR = 20.0
SHARE = 1e-3        # the share of power above the bandwidth


def bandwidth(t, q):
    """
    Give the positions' bandwidth: the frequency below which all but SHARE of their power lies.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times, evenly spaced (s).
    q : ndarray, shape (N, n)
        Joint positions (rad).

    Returns
    -------
    float
        The largest over the joints that move (Hz); 0 if none does.

    """
    x = q - q.mean(axis=0)
    power = np.abs(np.fft.rfft(x, axis=0)) ** 2
    f = np.fft.rfftfreq(len(t), t[1] - t[0])
    cumulative = np.cumsum(power, axis=0)
    moving = [j for j in range(q.shape[1]) if cumulative[-1, j] > 0]
    above = [np.searchsorted(cumulative[:, j], (1 - SHARE) * cumulative[-1, j]) for j in moving]
    return float(max((f[min(len(f) - 1, k)] for k in above), default=0.0))


def _central(x, h):
    """Five-point central difference along axis 0; the two samples at each end copied in."""
    y = np.empty_like(x)
    y[2:-2] = (x[:-4] - 8 * x[1:-3] + 8 * x[3:-1] - x[4:]) / (12 * h)
    y[:2], y[-2:] = y[2], y[-3]
    return y


def differentiate(t, q, cutoff):
    """
    Low-pass q without lag and differentiate it twice.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times, evenly spaced (s).
    q : ndarray, shape (N, n)
        Joint positions (rad).
    cutoff : float
        The filter's cut-off (Hz), below the Nyquist frequency.

    Returns
    -------
    q, dq, ddq : ndarray, shape (N, n)
        Filtered positions (rad), velocities (rad/s) and accelerations (rad/s^2).

    """
    h = t[1] - t[0]
    smooth = lowpass(t, q, cutoff)
    dq = _central(smooth, h)
    return smooth, dq, _central(dq, h)


def lowpass(t, x, cutoff):
    """
    Filter x forward and backward: ORDER's Butterworth squared, without phase lag.

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times, evenly spaced (s).
    x : ndarray, shape (N, n)
        The signal.
    cutoff : float
        The cut-off (Hz), below the Nyquist frequency.

    Returns
    -------
    ndarray, shape (N, n)
        The filtered signal.

    """
    b, a = signal.butter(ORDER, cutoff, fs=1.0 / (t[1] - t[0]))
    return signal.filtfilt(b, a, x, axis=0)


def span(cutoff, h, periods):
    """
    Give the half-width of `window`'s filter in samples: `periods` periods of the cut-off.

    Parameters
    ----------
    cutoff : float
        The cut-off (Hz).
    h : float
        The sampling step (s).
    periods : float
        The half-width in periods of the cut-off.

    Returns
    -------
    int
        The samples on each side of the centre.

    """
    return int(np.ceil(periods / (cutoff * h)))


def window(t, x, cutoff, periods):
    """
    Low-pass x by a zero-phase FIR filter that spans +-`periods` periods of the cut-off.

    A Hamming-windowed sinc (scipy.signal.firwin), symmetric, so without phase lag, applied
    centred. Each filtered sample is a sum over the samples within `span` of it and of no
    other: leaving out the filtered samples within the span of a stretch the model does not fit
    (a joint near a stop, where its Coulomb friction switches or sticks) and of the ends
    leaves none that it reached. filtfilt's Butterworth in its place reaches every sample, its
    tails decaying: on noise-free runs it left 1.5e-5 N m of ur5_like's held-out shoulder
    torque and 5e-5 of the gripper's base parameters, where this leaves 3e-10 and 8e-10 (the
    same noisy ratios within 0.01).

    Parameters
    ----------
    t : ndarray, shape (N,)
        Sample times, evenly spaced (s).
    x : ndarray, shape (N, m)
        The signal.
    cutoff : float
        The cut-off (Hz), below the Nyquist frequency.
    periods : float
        The filter's half-width, in periods of the cut-off.

    Returns
    -------
    ndarray, shape (N, m)
        The filtered signal; the first and last `span` samples see zeros beyond the ends.

    """
    h = t[1] - t[0]
    taps = signal.firwin(2 * span(cutoff, h, periods) + 1, cutoff, fs=1.0 / h)
    return signal.oaconvolve(x, taps[:, None], mode='same', axes=0)


def centred(effort):
    """
    Give the torque at each sample from joint_states' efforts, as `differentiate` sees it.

    A state's effort e[k] is the torque applied (held) over the step before it. The positions
    of a motion under held torques, differentiated as `differentiate` does (to fourth order),
    give at sample k the accelerations of the mean of the two steps about it scaled by
    x^2 / (4 sin^2(x / 2)) = 1 + x^2 / 12 + ..., x = omega h. So the torque at k is
    (-e[k-1] + 13 e[k] + 13 e[k+1] - e[k+2]) / 24, whose factor 1 + sin^2(x / 2) / 3 is the
    same to O(x^4); the mean of two at each end. The cubic through the four
    ((-1, 9, 9, -1) / 16: the torque half a step after the sample) left 1.2e-6 N m RMS of the
    held-out torque, and the base parameters 2.5e-6 off, on noise-free runs; this, 1.7e-7
    and 5.5e-7.

    Parameters
    ----------
    effort : ndarray, shape (N, n)
        The effort of each state (N m).

    Returns
    -------
    ndarray, shape (N, n)
        The torque at each sample (the last sample's own effort).

    """
    out = effort.copy()
    out[:-1] = 0.5 * (effort[:-1] + effort[1:])
    out[1:-2] = (13 * (effort[1:-2] + effort[2:-1]) - effort[:-3] - effort[3:]) / 24
    return out

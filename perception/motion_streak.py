"""A horizontal motion streak (the base turning while the camera exposes): how long it
is in a frame, and a filter that undoes most of it.

A streak of ``L`` pixels averages every pixel with its neighbours along the row: each
vertical edge becomes a ramp ``L`` pixels wide, while horizontal edges stay sharp. The
length is read from those ramps; the sharpening is a Wiener filter for a box of that
length, in one row direction only.
"""
from __future__ import annotations

import functools

import cv2
import numpy as np

# Ramps are measured on this many rows spread over the frame (every fourth of a 250 px
# one), across at most this many pixels in the middle of each: a streak is the same all
# over the frame, and that much of it holds a few hundred ramps.
ROWS_MEASURED = 62
ROW_SPAN_PX = 256
# A ramp counts when the grey level rises or falls by this much across it: weaker
# steps are mostly sensor noise and JPEG blocks, whose "ramps" are a pixel wide.
MIN_RAMP_STEP = 30.0
# Half the window a ramp is measured in, pixels: a ramp up to about twice as long fits.
RAMP_REACH_PX = 7
# Fewer ramps than this do not tell a streak from the scene's own soft edges.
MIN_RAMPS = 5
# Of the ramps' widths, the share below the answer: neighbouring edges (a tag's cells)
# cut a ramp's step short and make it look narrower, never wider, so the streak shows
# in the upper part of the widths, not in their median.
RAMP_PERCENTILE = 75.0


def streak_length_px(gray: np.ndarray) -> float | None:
    """Estimates the length of a horizontal motion streak across a frame, in pixels.

    Args:
        gray: HxW uint8 grey image.

    Returns:
        The streak's length in pixels (about 1 to 2 for a frame without one: the
        optics and JPEG soften every edge a little), or None when the frame has too
        few edges to tell.
    """
    height, width = gray.shape
    step = max(1, (height - 2) // ROWS_MEASURED)
    left = max(0, (width - ROW_SPAN_PX) // 2)
    span = gray[:, left:left + ROW_SPAN_PX]
    # Each measured row is the mean of three (noise, not the streak, is smoothed).
    rows = span[1:-1:step].astype(np.float32)
    rows += span[0:-2:step]
    rows += span[2::step][:len(rows)]
    rows *= 1.0 / 3.0
    reach = RAMP_REACH_PX
    slope = np.abs(np.diff(rows, axis=1))
    steepest = cv2.dilate(slope, np.ones((1, 2 * reach - 1), np.uint8))
    step = np.abs(rows[:, 2 * reach:] - rows[:, :-2 * reach])
    # A ramp is where the slope peaks; its width is the step across it over that peak.
    middle = slice(reach - 1, reach - 1 + step.shape[1])
    centre = slope[:, middle]
    peak = (centre >= steepest[:, middle]) & (step > MIN_RAMP_STEP) & (centre > 0.0)
    widths = step[peak] / centre[peak]
    if widths.size < MIN_RAMPS:
        return None
    rank = int(round(RAMP_PERCENTILE / 100.0 * (widths.size - 1)))
    return float(np.partition(widths, rank)[rank])


@functools.lru_cache(maxsize=64)
def sharpening_kernel(shortest_px: float, longest_px: float, noise_ratio: float) -> np.ndarray:
    """A 1 x N float32 filter that undoes horizontal streaks of ``shortest_px`` to ``longest_px``.

    It is the Wiener filter for a streak whose length is spread evenly over that range,
    so an estimate that is a pixel off still sharpens instead of ringing; ``noise_ratio``
    is the noise-to-signal power that keeps it from amplifying what the streak erased.

    Args:
        shortest_px: the shortest streak length covered, pixels.
        longest_px: the longest, pixels (at least ``shortest_px``).
        noise_ratio: noise-to-signal power ratio, positive.

    Returns:
        The filter taps, summing to 1 (flat areas keep their grey level).
    """
    size = 256
    # Taps out to the longest streak either side keep 99 % of the filter's energy.
    half = int(np.ceil(longest_px))
    responses = np.array([np.fft.rfft(_box(length, size)) for length in np.linspace(shortest_px, longest_px, 7)])
    wiener = np.conj(responses).mean(axis=0) / ((np.abs(responses) ** 2).mean(axis=0) + noise_ratio)
    impulse = np.roll(np.fft.irfft(wiener, n=size), size // 2)
    taps = impulse[size // 2 - half:size // 2 + half + 1]
    return (taps / taps.sum()).astype(np.float32)[None, :]


def sharpen_streak(gray: np.ndarray, kernel: np.ndarray) -> np.ndarray:
    """Applies a ``sharpening_kernel`` along the rows of a uint8 grey image; returns uint8."""
    sharp = cv2.filter2D(gray.astype(np.float32), -1, kernel, borderType=cv2.BORDER_REFLECT)
    return np.clip(sharp, 0.0, 255.0).astype(np.uint8)


def _box(length_px: float, size: int) -> np.ndarray:
    """A centred box of ``length_px`` (fractional ends weighted), circular over ``size`` samples."""
    offsets = np.arange(size, dtype=np.float64)
    offsets[offsets > size // 2] -= size
    half = max(length_px, 1e-6) / 2.0
    weights = np.clip(np.minimum(offsets + 0.5, half) - np.maximum(offsets - 0.5, -half), 0.0, None)
    return weights / weights.sum()

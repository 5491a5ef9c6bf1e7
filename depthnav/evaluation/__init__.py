"""Measuring: evaluation against baselines, plots, video, SSIM and backend checks, bench."""

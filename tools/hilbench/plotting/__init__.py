"""Figures for hil-sim / hil-plant run directories (used by tools/plot).

Modules:
  data    reading log.csv, metrics.json, reference, sweep and timing CSVs; BadInput
  style   shared drawing helpers (Δ shading, ±T lines, decimation, saving)
  runs    per-run figures (error, input, tracking, theta) and run overlays
  sweep   rate × latency heat maps
  timing  firmware wake-up / compute timing and command latency
  cli     the command line of tools/plot
"""

"""Ride, road-holding and fatigue metrics (see docs/metrics.md).

Modules: :mod:`.iso2631` (ISO 2631-1:1997 weightings and evaluation), :mod:`.exposure`
(comfort reactions, health guidance caution zone, EU Directive 2002/44/EC, 1/3-octave bands,
ISO 2631:1985 boundaries), :mod:`.vehicle_metrics` (DLC, travel, wheel hop, Verros J,
Eltaeb and Esmaio's f1-f3, settling time), :mod:`.fatigue` (rainflow, Miner) and :mod:`.score`
(everything for one time history); :mod:`.record` (sampling rate and shortest record, without
scipy).
"""

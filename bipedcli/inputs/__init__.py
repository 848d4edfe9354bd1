"""Demonstrations in (text, markers, OpenSim, CSV, C3D), heel-strike events, and learning DMP weights from them (biped learn)."""

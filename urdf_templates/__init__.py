"""Jinja2 templates of the generated URDF files, shipped as package data (see doors.urdf)."""

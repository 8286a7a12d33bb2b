"""Jinja2 templates of the generated URDF files. The repository keeps them here; the wheel
installs this folder as ``doors/urdf_templates/`` (package data, see pyproject.toml), and
``doors.urdf.template_folder`` finds it in either place."""

"""The data pipeline: sampled doors -> rendered images and planned rewards -> a zarr store.

The layer above the door library (``doors.params``, ``doors.urdf``, ...) and planning, below
``learning`` (docs/conventions.md, "Layers"):

- ``cameras``: where a door's images are taken from (pure numpy);
- ``looks``: how they look apart from the geometry, and the random looks (pure numpy);
- ``channels``: what a view gives besides its image (depth, segmentation; constants);
- ``render``: off-screen images of a door's URDF (pyrender, EGL);
- ``store``: the store's format (schema, configuration; creating, opening, writing, reading);
- ``integrity``: block digests, verification, decode errors;
- ``generation``: doors -> arrays, block by block through an engine, into the store;
- ``inspection``: what a store holds and whether it is whole;
- ``sheet``: a contact sheet of a store's doors;
- ``dataset``: the torch ``Dataset`` over a store and the labeled subset of its doors.

Their command lines keep their names: ``python -m doors.generate``, ``doors.inspect`` and
``doors.show`` (doors/generate.py, inspect.py, show.py, each the parser over these modules).
Importing this package imports none of its modules.
"""

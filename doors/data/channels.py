"""What a rendered view can give besides its image: the names the renderer and the store share.

Pure constants (no renderer, no zarr): :mod:`doors.data.render` draws the channels,
:mod:`doors.data.store` stores the ones a store asks for (``GenerateConfig.channels``).
"""

CHANNELS = ("rgb", "depth", "segmentation")
"""The image (H, W, 3) uint8; the depth (H, W) float32 [m] along the camera's axis, 0 where
nothing is drawn; the segmentation (H, W) uint8 into :data:`SEGMENTATION_CLASSES`."""
SEGMENTATION_CLASSES = ("background", "board", "leaf", "handle")
"""The segmentation's labels, by index: the board is the ``base`` link's visuals (the frame and
the hinge barrel), the handle the ``handle`` link's, the leaf every other moving link's; the
backdrop and the distractors of a varied look are background."""

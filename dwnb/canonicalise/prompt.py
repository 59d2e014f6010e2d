"""The instruction a generative model gets to canonicalise a photo (as in DressWild)."""

CANONICAL_PROMPT = (
    "Redraw this photo as a full-body image of the same person wearing exactly the same garments "
    "(same cut, length, colours, prints and details), standing in a T-pose: upright, facing the camera "
    "straight on, arms stretched out horizontally to the sides, legs straight and slightly apart. "
    "Front view at eye level, the whole body in the frame, plain light grey background, even studio "
    "lighting, no other people or objects."
)

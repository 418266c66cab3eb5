"""Robot descriptions and the backends compiled from them."""

from .description import BASE, Frame, ModelFileError, RobotDescription, parse_description, read_description

__all__ = ["BASE", "Frame", "ModelFileError", "RobotDescription", "parse_description", "read_description"]

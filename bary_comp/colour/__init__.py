"""Colour spaces of inputs and outputs, the working space of the blend, and conversions."""

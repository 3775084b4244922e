"""Image files at the edges of the pipeline: headers, pixels in, pixels out."""

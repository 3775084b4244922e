"""Files at the edges of the pipeline: sequences, image headers and pixels, video, temporary files."""

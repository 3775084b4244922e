"""The scene stage, ``bary-comp scene``: T0, T1 and W rendered from a proxy scene on Blender.

Blender runs in a process of its own, driven by the script in ``inblender/`` (which imports
nothing of bary-comp; docs/scene-protocol.md is the contract between the two). This side finds
and starts Blender (``blender.py``, ``setup.py`` for the bpy-wheel environment), describes the
scene (``describe.py``), builds the requests (``request.py``), keeps every pass's frames in a
cache keyed by what each depends on (``cache.py``), lays them out in a passes folder
(``passes_dir.py``) with a recipe that composites them (``shot.py``), and runs it all
(``stage.py``; on Dask: ``distributed.py``).
"""

"""OpenImageIO reports errors on objects and globally; some messages are not valid UTF-8."""

from __future__ import annotations


def error_text(*sources) -> str:
    """The first non-empty error message of ``sources`` (ImageInput/ImageOutput/ImageBuf), then
    of OIIO's global error, decoded leniently."""
    import OpenImageIO as oiio

    for source in (*sources, oiio):
        if source is None:
            continue
        try:
            text = source.geterror()
        except UnicodeDecodeError as exc:
            text = exc.object.decode("utf-8", "replace") if isinstance(exc.object, bytes) else "unreadable error text"
        except Exception:  # noqa: BLE001 - a failing error getter must not hide the real error
            continue
        text = (text or "").strip()
        if text:
            return " ".join(text.split())
    return "unknown OpenImageIO error"

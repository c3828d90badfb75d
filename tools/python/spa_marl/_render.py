"""Render modes: "rgb_array" frames come from C++ (flocking: environments/flocking/episode_raster.hpp;
mpe-spread: MPE2's picture, tools/python/env_extras.cpp); "human" shows them in a Tk window, where a
display and tkinter exist."""

import os
import sys
import time


def check_render_mode(render_mode, allowed):
    """render_mode itself when it is None or one of `allowed` that can work here; ValueError
    for another value, RuntimeError for "human" without a display or without tkinter."""
    if render_mode is None:
        return None
    if render_mode not in allowed:
        raise ValueError(f"invalid render_mode = {render_mode!r}: expected None or one of "
                         f"{', '.join(repr(m) for m in allowed)}")
    if render_mode == "human":
        if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise RuntimeError("render_mode = 'human' needs a display, and neither DISPLAY nor "
                               "WAYLAND_DISPLAY is set: use render_mode='rgb_array' for frames as arrays")
        try:
            import tkinter  # noqa: F401
        except ImportError:
            raise RuntimeError(f"render_mode = 'human' draws with tkinter, which {sys.executable} cannot "
                               "import (Debian: apt-get install python3-tk): use render_mode='rgb_array' "
                               "for frames as arrays") from None
    return render_mode


class HumanWindow:
    """A Tk window showing the latest frame, opened by the first show(), at most `fps` frames a
    second."""

    def __init__(self, title, fps):
        self._title = title
        self._period = 1.0 / fps
        self._root = self._label = self._image = None
        self._last = 0.0

    def show(self, frame):
        import tkinter
        if self._root is None:
            self._root = tkinter.Tk()
            self._root.title(self._title)
            self._label = tkinter.Label(self._root)
            self._label.pack()
        height, width, _ = frame.shape
        # binary PPM: Tk reads it without an imaging library
        self._image = tkinter.PhotoImage(data=b"P6 %d %d 255\n" % (width, height) + frame.tobytes(),
                                         format="PPM")
        self._label.configure(image=self._image)
        self._root.update()
        wait = self._last + self._period - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        self._last = time.monotonic()

    def close(self):
        if self._root is not None:
            self._root.destroy()
        self._root = self._label = self._image = None

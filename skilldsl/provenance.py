"""Where a result came from: the skilldsl checkout's commit, recorded in run and score summaries."""

from __future__ import annotations

from pathlib import Path


def git_commit() -> str | None:
    """The commit of the skilldsl checkout (with "+dirty" when it has changes), or None."""
    import subprocess
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        if head.returncode != 0:
            return None
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=5)
        return head.stdout.strip() + ("+dirty" if dirty.returncode == 0 and dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return None


__all__ = ["git_commit"]

"""Write web/src/protocol.ts from src/fosssim/server/protocol.py (--check: only compare)."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from fosssim.server.typescript import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main())

"""`python -m mdsl` is `mdslc`."""
import sys

from .cli import main

sys.exit(main())

"""`python -m knobfusion.analysis RESULTS... --out DIR`: see analyze.py."""
import sys

from .analyze import main

sys.exit(main())

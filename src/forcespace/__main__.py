import sys

from forcespace.cli import main

sys.exit(main())

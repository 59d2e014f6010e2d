import sys

from dwnb.cli import main

sys.exit(main())

import sys

from cablesag.cli.main import main

# Guarded: the worker processes of a LocalCluster (--scheduler local) import this module again.
if __name__ == "__main__":
    sys.exit(main())

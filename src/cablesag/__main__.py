import sys

from cablesag.cli.main import main

sys.exit(main())

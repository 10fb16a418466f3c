from wallfriction.cli import main

raise SystemExit(main())

from algos.cli import main

raise SystemExit(main())

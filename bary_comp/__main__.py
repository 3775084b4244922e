from bary_comp.cli import main

main()

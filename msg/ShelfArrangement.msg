# A shelf arrangement tau = (n rows, m columns, s stacks, d^n row gap, d^m column gap), thesis 6.2.2.
# Rows are depth (front to back), columns width (left to right), stacks height, on the shelf board.
int8 ROWS_AS_MANY_AS_FIT=2   # n = 2 means as many rows as fit on the board
int8 GAP_TOUCHING=0
int8 GAP_APART=1
int8 UNSET=-1                # a gap with only one row/column; a parameter with no value

int8 rows                    # n: 1 or ROWS_AS_MANY_AS_FIT (UNSET: not known / not specified)
int8 columns                 # m: 1..7
int8 stacks                  # s: 1..5, 5 = five or more
int8 row_gap                 # d^n: GAP_TOUCHING, GAP_APART or UNSET
int8 column_gap              # d^m
float64 probability          # posterior P(tau | tau_M, S); 0 where not a proposal
uint32 rank                  # 1 = most likely; 0 where not ranked
string text                  # in words: "as many rows as fit x 3 columns x 1 stack, rows touching"

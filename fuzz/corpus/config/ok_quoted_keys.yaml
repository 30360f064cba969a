"experiment": {'conditions': ["reactive"]}

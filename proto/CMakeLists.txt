# wire schema: see shellsmooth/v1

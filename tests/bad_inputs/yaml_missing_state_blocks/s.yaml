name: x
trajectory: {file: truth.csv}

(define (problem study-task3-swap)
(:domain iRoPro)
(:objects
 posA posB posC posM - position
 obj1 obj2 - base)
(:init (clear obj1) (on obj1 posA) (clear obj2) (on obj2 posB)
 (clear posC) (not(clear posB)) (not(clear posA)) (clear posM)
 (stackable obj1 obj2) (stackable obj1 posA) (stackable obj1 posB)
 (stackable obj1 posC) (stackable obj1 posM) (flat obj1)
 (stackable obj2 obj1) (stackable obj2 posA) (stackable obj2 posB)
 (stackable obj2 posC) (stackable obj2 posM) (flat obj2)
 (flat posA) (flat posB) (flat posC) (flat posM))
(:goal (on obj1 posB) (on obj2 posA))
)

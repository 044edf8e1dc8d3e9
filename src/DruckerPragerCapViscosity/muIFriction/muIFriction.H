/*---------------------------------------------------------------------------*\
  =========                 |
  \\      /  F ield         | foam-bulk: bulk solids in OpenFOAM
   \\    /   O peration     |
    \\  /    A nd           | Built against OpenFOAM v1912 (openfoam.com)
     \\/     M anipulation  |
-------------------------------------------------------------------------------
License
    GNU General Public License v3 or later, as OpenFOAM.

Class
    Foam::muIFriction

Description
    The rate-dependent friction coefficient of DruckerPragerCap's rheology
    muI (not in the seed paper): the mu(I) law of dense granular flow.

    Inertial number (GDR MiDi 2004), with the strain rate gammaDot of eq 2
    (strainRate() = sqrt(2)|symm(grad U)|, Jop's |gammaDot|), the particle
    size d_p and the particle density rho_s:
    \f[ I = \frac{\dot\gamma\, d_p}{\sqrt{p/\rho_s}} \f]
    with p [Pa] floored at VSMALL (at and above the free surface I is large
    and mu is mu_s + muDelta).

    Friction (Jop, Forterre & Pouliquen, Nature 441, 2006, eq 2), from the
    material's own static friction mu_s = tan(phi_beta)/sqrt(3):
    \f[ \mu_J(I) = \mu_s + \frac{\Delta\mu}{I_0/I + 1} \f]

    Partial regularisation (Barker & Gray, J. Fluid Mech. 828, 2017,
    eqs 6.3-6.4): the incompressible mu(I) equations are ill posed where
    (Barker, Schaeffer, Bohorquez & Gray, J. Fluid Mech. 779, 2015; B&G
    eq 3.9), with nu = I mu'/mu,
    \f[ C = 4\nu^2 - 4\nu + \mu^2 (1 - \nu/2)^2 > 0 \f]
    which on the Jop curve is every I below I_1^N, the smallest root of
    C = 0, and every I above a second root (high I, not regularised here).
    Below I_1^N the curve is replaced by
    \f[ \mu(I) = \sqrt{\frac{\alpha}{\ln(A_-/I)}}, \quad
        A_- = I_1^N \exp\left(\frac{\alpha}{\mu_J(I_1^N)^2}\right) \f]
    which is continuous at I_1^N for every alpha and has nu = mu^2/(2 alpha);
    it is well posed at every I < I_1^N where alpha <= alpha_1 =
    mu_J(I_1^N)^2/(2 nu_J(I_1^N)), the alpha at which the slope mu' is also
    continuous (the default; Barker & Gray take alpha = 1.9 for glass beads,
    just below their alpha_1). mu tends to 0 as I tends to 0: the
    regularised material has no yield stress; it creeps where it would rest.

Usage
    Keywords of DruckerPragerCapCoeffs read where rheology is muI:
    \table
        Property       | Description                            | Required | Default
        particleSize   | particle size d_p [m], > 0             | yes      |
        rhoS           | particle density rho_s [kg/m3], > 0    | yes      |
        muDelta        | friction increase Delta mu [-], >= 0   | no       | 0.28
        I0             | inertial number scale I_0 [-], > 0     | no       | 0.4
        regularisation | none or BarkerGray                     | no       | none
        alphaReg       | Barker & Gray's alpha, (0, alpha_1]    | no       | alpha_1
    \endtable
    alphaReg is read only with regularisation BarkerGray; where the Jop curve
    is ill posed at every I (no root of C) that regularisation stops with a
    FatalIOError.

SourceFiles
    muIFriction.C

\*---------------------------------------------------------------------------*/

#ifndef muIFriction_H
#define muIFriction_H

#include "dictionary.H"
#include "Enum.H"

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

namespace Foam
{

/*---------------------------------------------------------------------------*\
                        Class muIFriction Declaration
\*---------------------------------------------------------------------------*/

class muIFriction
{
public:

    //- Regularisation of the friction at low inertial number
    enum class regularisationType { none, BarkerGray };

    //- Names of the regularisations
    static const Enum<regularisationType> regularisationTypeNames;


private:

    // Private data

        //- Static friction mu_s = tan(phi_beta)/sqrt(3) [-]
        scalar muS_;

        //- Friction increase Delta mu [-]
        scalar muDelta_;

        //- Inertial number scale I_0 [-]
        scalar I0_;

        //- Particle size [m]
        scalar particleSize_;

        //- Particle density [kg/m3]
        scalar rhoS_;

        //- Regularisation at low I
        regularisationType regularisation_;

        //- Switch point I_1^N: the smallest root of C on the Jop curve
        scalar I1_;

        //- Barker & Gray's alpha in use
        scalar alphaReg_;

        //- The alpha of a slope continuous at I_1^N
        scalar alphaC1_;

        //- Barker & Gray's A_- (eq 6.4)
        scalar A_;


    // Private Member Functions

        //- C of the Jop curve at I
        scalar wellPosednessJop(const scalar I) const;

        //- Find I_1^N, alpha_1 and A_-; FatalIOError where C has no root
        void findSwitchPoint(const dictionary& dict);


public:

    // Constructors

        //- Construct from DruckerPragerCapCoeffs and mu_s
        muIFriction(const dictionary& coeffs, const scalar muS);


    // Member Functions

        //- Read and check the coefficients; FatalIOError on a bad value
        void read(const dictionary& coeffs, const scalar muS);

        //- The inertial number at strain rate gammaDot [1/s] and p [Pa]
        scalar I(const scalar gammaDot, const scalar p) const;

        //- Jop's mu(I)
        scalar muJop(const scalar I) const;

        //- Its slope d mu_J/dI
        scalar muJopSlope(const scalar I) const;

        //- The friction coefficient at I: Jop's, regularised below I_1^N
        scalar mu(const scalar I) const;

        //- Barker & Gray's eq 3.9: C(mu, nu), nu = I mu'/mu; C > 0 ill posed
        static scalar wellPosedness(const scalar mu, const scalar nu);

        //- The switch point I_1^N (0 without the regularisation)
        scalar I1() const
        {
            return I1_;
        }

        //- Barker & Gray's alpha (0 without the regularisation)
        scalar alphaReg() const
        {
            return alphaReg_;
        }

        //- Barker & Gray's A_- (0 without the regularisation)
        scalar A() const
        {
            return A_;
        }

        //- Regularisation in use
        regularisationType regularisation() const
        {
            return regularisation_;
        }
};


// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

} // End namespace Foam

// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //

#endif

// ************************************************************************* //
